"""EpisodeTally (papl/runners/episodes.py): ended episodes' returns and lengths, by environment."""
import numpy as np
import torch

from papl.runners.episodes import EpisodeTally


def test_tally_splits_episodes_by_environment_and_runs_on_across_clear():
    t = EpisodeTally(3)
    t.record(torch.tensor([1.0, 2.0, 3.0]), torch.tensor([0, 0, 1]), {"log": {"a": 1.0}})
    t.clear()                                      # env 0 and 1 run on
    t.record(torch.tensor([1.0, 2.0, 3.0]), torch.tensor([1, 0, 0]), {"log": {"a": 3.0, "b": float("nan")}})
    t.record(torch.tensor([1.0, 2.0, 3.0]), torch.tensor([0, 1, 0]), {})
    assert t.ended == [(2.0, 2.0, 0), (6.0, 3.0, 1)]
    assert t.episodes() == (4.0, 2.5)
    assert t.episodes(np.array([False, True, True])) == (6.0, 3.0)
    assert t.episodes(np.array([False, False, True])) is None
    assert t.log_means() == {"a": 3.0, "b": None}
