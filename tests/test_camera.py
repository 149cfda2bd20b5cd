"""Belly camera (paper Sec. IV-B, Fig. 2): the fast deck mask agrees with PyBullet's own renderer."""
import numpy as np

from papl.sensors.belly_camera import CameraSpec, augment, deck_mask_from_rgb, iou, mask_agreement


def test_fast_mask_agrees_with_the_renderer_over_100_random_poses():
    r = mask_agreement(num_poses=100, seed=1)
    ious = np.array(r["ious"])
    assert ious.mean() >= 0.9, (ious.mean(), np.sort(ious)[:5])
    assert r["poses_deck_out_of_view"] >= 3          # the set includes poses with the deck out of view
    assert np.median(ious) >= 0.95


def test_hsv_filter_keeps_only_the_deck_colour():
    rgb = np.zeros((4, 4, 3), np.uint8)
    rgb[0, 0] = (255, 0, 255); rgb[0, 1] = (120, 0, 120)          # the deck, lit and in shade
    rgb[1, 0] = (255, 0, 0); rgb[1, 1] = (40, 40, 40); rgb[1, 2] = (255, 255, 255)
    m = deck_mask_from_rgb(rgb)
    assert m[0, 0] == 1 and m[0, 1] == 1 and m[1].sum() == 0


def test_iou_counts_two_empty_masks_as_agreement():
    a = np.zeros((2, 8, 8), np.uint8); b = a.copy()
    a[1, :4] = 1; b[1, :2] = 1
    np.testing.assert_allclose(iou(a, b), [1.0, 0.5])


def test_augmentation_blanks_or_salts_at_the_configured_rates():
    spec = CameraSpec()
    m = np.ones((2000, spec.height // 8, spec.width // 8), np.uint8)
    out = augment(m, np.random.default_rng(0), p_noise=0.3, noise_density=0.1, p_blank=0.2)
    blank = out.reshape(len(out), -1).sum(1) == 0
    salted = ~blank & (out.reshape(len(out), -1).mean(1) < 1.0)
    assert abs(blank.mean() - 0.2) < 0.03 and abs(salted.mean() - 0.3) < 0.03
    assert abs(1.0 - out[salted].mean() - 0.1) < 0.01
    assert m.min() == 1                                  # the input is not modified
