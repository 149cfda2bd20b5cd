#!/usr/bin/env python
"""When the rider hops onto the deck in each clock cycle, and how often a cycle falls after each timing (issue 11).

Reads the per-step traces that ``trace_falls.py --trace_out`` writes (every trial's phase, feet on the deck and
terminations).  For every cycle of every trial that is alive when the clock reaches 1.4 pi (PUSHING's second
half), the hop is the first step in [1.4 pi, 2.2 pi) with at least --feet feet on the deck; the cycle falls if
the trial ends before the clock reaches 0.6 pi of the CARVING that follows (the mount and the first half of the
carve, where a failed hop ends).  The clock is unwrapped, so any T_phi and phi_0 are read from the phase itself.

  python scripts/hop_timing.py docs/results/<trace>.npz [more traces: pooled]

Prints the cycles and their falls by the hop's phase (0.1 pi bins, "none": no hop in the window) and by cycle
index; the last line is a JSON summary.

With ``--precursors LO,HI`` (units of pi, e.g. 1.3,1.6: PUSHING before the hop) it also reads what each cycle did
then: the mean of every traced field over the cycle's steps in [LO, HI) (the deck's roll, the trunk's roll and
lateral offset, the feet), the share of those steps with no left foot on the ground and with a right foot off the
deck, and prints per field the fallen cycles' and the kept cycles' mean and std and the cycles and falls by
quartile of the field (session 37: whether the push's state foretells the hop's falls).

  python scripts/hop_timing.py docs/results/<trace>.npz --precursors 1.3,1.6

With ``--profile LO,HI,STEP`` (units of pi) it prints how the cycles went through [LO, HI): every field's mean in
each STEP-wide bin, for the cycles kept, those that fell after a hop and those that fell without one (session 48:
the board's speed and the trunk's roll through the push, the hop and the mount).

  python scripts/hop_timing.py docs/results/<trace>.npz --profile 1.3,2.2,0.05
"""
import argparse
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from papl.envs.phase_windows import VIOLATION_WINDOWS  # noqa: E402

MOUNT_END = {name: end for name, _, end in VIOLATION_WINDOWS}["mount"]      # 2.2: the mount window's end
HOP_WINDOW = (1.4, MOUNT_END)     # units of pi: PUSHING's second half and the mount window
FALL_BY = 2.6               # units of pi: a fall before this (0.6 pi of the next CARVING) counts against the hop


def hop_cycles(phase: np.ndarray, feet_on_deck: np.ndarray, ended: np.ndarray, feet: int = 3,
               fields: dict | None = None, window: tuple[float, float] | None = None) -> list[dict]:
    """One record per (trial, cycle) alive at the cycle's 1.4 pi: {trial, cycle, hop (the phase in units of pi,
    in [1.4, 2.2), of the first step with >= feet on the deck; NaN: none), fell}.  Arrays (steps, trials).
    With ``fields`` ({name: (steps, trials) array}) and ``window`` (lo, hi in units of pi of the cycle, hi <= 1.4
    + 2, lo >= 2.2 - 2: within the record's cycle) each record also holds every field's mean over the cycle's steps
    in [lo, hi) before the trial's end (NaN where none)."""
    phase, feet_on_deck, ended = (np.asarray(x) for x in (phase, feet_on_deck, ended))
    if not (phase.shape == feet_on_deck.shape == ended.shape) or phase.ndim != 2:
        raise ValueError(f"phase, feet_on_deck and ended must be (steps, trials) arrays of one shape, got "
                         f"{phase.shape}, {feet_on_deck.shape}, {ended.shape}")
    ended = ended.astype(bool)
    steps = len(phase)
    cum = np.unwrap(phase, axis=0) / math.pi                  # units of pi, increasing
    end_step = np.where(ended.any(0), ended.argmax(0), steps)  # the first termination (the trial's violation)
    out = []
    for j in range(phase.shape[1]):
        e = int(end_step[j])
        c = np.where(np.arange(steps) < e, cum[:, j], np.inf)   # after the first termination the clock restarts
        k = int(np.floor((c[0] - HOP_WINDOW[0]) / 2.0)) + 1 if c[0] > HOP_WINDOW[0] else 0   # whole windows only
        while True:
            lo, hi = HOP_WINDOW[0] + 2 * k, HOP_WINDOW[1] + 2 * k
            start = int(np.searchsorted(c, lo))
            if start >= e:                  # ended (or the ride stopped) before this cycle's 1.4 pi
                break
            on = feet_on_deck[start:int(np.searchsorted(c, hi)), j] >= feet
            hop = float(c[start + int(on.argmax())] - 2 * k) if on.any() else math.nan
            by = int(np.searchsorted(c, FALL_BY + 2 * k))     # e where it ended first
            if by >= steps:                 # the ride stopped before the cycle could be judged
                break
            rec = {"trial": j, "cycle": k, "hop": hop, "fell": bool(by == e)}
            if fields:
                w0, w1 = (int(np.searchsorted(c, x + 2 * k)) for x in window)
                for name, x in fields.items():
                    rec[name] = float(np.mean(x[w0:w1, j])) if w1 > w0 else math.nan
            out.append(rec)
            if by == e:
                break
            k += 1
    return out


def summarize(records: list[dict]) -> dict:
    """Cycles and falls by the hop's 0.1 pi bin ("none": no hop) and by cycle index."""
    by_bin, by_cycle = {}, {}
    for r in records:
        b = "none" if math.isnan(r["hop"]) else f"{math.floor(r['hop'] * 10 + 1e-9) / 10:.1f}"
        for table, key in ((by_bin, b), (by_cycle, str(r["cycle"]))):
            c = table.setdefault(key, {"cycles": 0, "fell": 0})
            c["cycles"] += 1; c["fell"] += int(r["fell"])
    hops = [r["hop"] for r in records if not math.isnan(r["hop"])]
    return {"cycles": len(records), "fell": sum(r["fell"] for r in records),
            "hop_median_pi": float(np.median(hops)) if hops else None,
            "by_hop_phase_pi": dict(sorted(by_bin.items())), "by_cycle": dict(sorted(by_cycle.items(), key=lambda t: int(t[0])))}


def precursor_fields(trace) -> dict:
    """The per-step fields of a trace_falls.py trace whose window means hop_cycles reads: the deck's and the
    trunk's roll, the trunk's and the right feet's lateral offset, the feet on the deck, the left feet on the
    ground, the board's forward speed and the trunk's lateral speed over it where the trace has them (session 48;
    right_ground, the clock and the ends are not read), and two stance shares (no left foot on the
    ground, fewer than two feet on the deck)."""
    out = {k: np.asarray(trace[k], float) for k in ("deck_roll", "trunk_roll", "trunk_y", "right_feet_y",
                                                      "feet_on_deck", "left_ground", "board_speed", "trunk_vy")
           if k in trace}
    if "left_ground" in trace:
        out["no_left_foot_down"] = (np.asarray(trace["left_ground"]) == 0).astype(float)
    if "feet_on_deck" in trace:     # in PUSHING: a right foot off the deck (the left feet are on the ground)
        out["feet_on_deck_below_2"] = (np.asarray(trace["feet_on_deck"]) < 2).astype(float)
    return out


def precursors(records: list[dict], names) -> dict:
    """Per field: the fallen and the kept cycles' mean and std, and {cycles, fell} by quartile of the field."""
    out = {}
    fell = np.array([r["fell"] for r in records], bool)
    for n in names:
        x = np.array([r[n] for r in records], float)
        ok = ~np.isnan(x)
        x, f = x[ok], fell[ok]
        if len(x) == 0:
            continue
        edges = np.quantile(x, [0.0, 0.25, 0.5, 0.75, 1.0])
        q = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, 3)
        out[n] = {"fell_mean": float(x[f].mean()) if f.any() else None, "fell_std": float(x[f].std()) if f.any() else None,
                  "kept_mean": float(x[~f].mean()) if (~f).any() else None,
                  "kept_std": float(x[~f].std()) if (~f).any() else None,
                  "quartile_edges": [float(e) for e in edges],
                  "by_quartile": [{"cycles": int((q == i).sum()), "fell": int(f[q == i].sum())} for i in range(4)]}
    return out


PROFILE_GROUPS = (("kept", lambda r: not r["fell"]), ("fell_after_hop", lambda r: r["fell"] and not math.isnan(r["hop"])),
                  ("fell_no_hop", lambda r: r["fell"] and math.isnan(r["hop"])))


def profile(traces, feet: int, lo: float, hi: float, step: float) -> dict:
    """Each traced field's mean over the cycles of each PROFILE_GROUPS group in every ``step``-wide bin of [lo, hi)
    (units of pi of the cycle; NaN where no cycle of the group has steps there, after its end): {"bins": [bin
    starts], group: {"cycles": n, field: [means]}}.  ``traces``: loaded trace_falls.py --trace_out files."""
    bins = [round(lo + i * step, 6) for i in range(int(math.floor((hi - lo) / step + 1e-9)))]
    out = {"bins": bins}
    per_bin = []
    for b in bins:
        recs = []
        for d in traces:
            recs += hop_cycles(d["phase"], d["feet_on_deck"], d["ended"], feet, precursor_fields(d), (b, b + step))
        per_bin.append(recs)
    first = per_bin[0] if per_bin else []
    names = [n for n in (first[0] if first else {}) if n not in ("trial", "cycle", "hop", "fell")]
    for group, member in PROFILE_GROUPS:
        keep = [member(r) for r in first]                 # every bin lists the same cycles in the same order
        g = {"cycles": int(sum(keep))}
        for n in names:
            col = []
            for recs in per_bin:
                x = np.array([r[n] for r, k in zip(recs, keep) if k], float)
                col.append(float(np.nanmean(x)) if x.size and not np.isnan(x).all() else math.nan)
            g[n] = col
        out[group] = g
    return out


def _window(text: str, parts: int):
    """LO,HI[,STEP] (units of pi) within one cycle's reach of the hop window, or None where it is not."""
    try:
        w = tuple(float(x) for x in text.split(","))
    except ValueError:
        return None
    if len(w) != parts or not (MOUNT_END - 2.0 <= w[0] < w[1] <= HOP_WINDOW[0] + 2.0):
        return None
    if parts == 3 and not 0.0 < w[2] <= w[1] - w[0]:
        return None
    return w


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("traces", nargs="+", help="trace_falls.py --trace_out files (.npz), pooled")
    p.add_argument("--feet", type=int, default=3, help="feet on the deck that make a hop (1-4)")
    p.add_argument("--precursors", default=None, metavar="LO,HI",
                   help="units of pi of a cycle, 0.2 <= LO < HI <= 3.4: each field's mean there, fallen vs kept")
    p.add_argument("--profile", default=None, metavar="LO,HI,STEP",
                   help="units of pi of a cycle, 0.2 <= LO < HI <= 3.4, 0 < STEP <= HI - LO: each field's mean in "
                        "every bin, for the kept cycles, those that fell after a hop and those that fell without")
    a = p.parse_args(argv)
    if not 1 <= a.feet <= 4:
        print(f"hop_timing.py: error: --feet must be 1-4, got {a.feet}", file=sys.stderr)
        return 2
    window = prof = None
    bounds = f"{MOUNT_END - 2.0:.1f} <= LO < HI <= {HOP_WINDOW[0] + 2.0:.1f} (units of pi)"
    if a.precursors is not None:
        window = _window(a.precursors, 2)
        if window is None:
            print(f"hop_timing.py: error: --precursors must be LO,HI with {bounds}, got {a.precursors!r}",
                  file=sys.stderr)
            return 2
    if a.profile is not None:
        prof = _window(a.profile, 3)
        if prof is None:
            print(f"hop_timing.py: error: --profile must be LO,HI,STEP with {bounds} and 0 < STEP <= HI - LO, got "
                  f"{a.profile!r}", file=sys.stderr)
            return 2
    records, loaded = [], []
    for f in a.traces:
        try:
            d = dict(np.load(f))
            fields = precursor_fields(d) if window else None
            recs = hop_cycles(d["phase"], d["feet_on_deck"], d["ended"], a.feet, fields, window)
        except (OSError, KeyError, ValueError) as e:
            print(f"hop_timing.py: error: {f}: {e} (expected a trace_falls.py --trace_out file)", file=sys.stderr)
            return 2
        records += recs
        loaded.append(d)
    s = summarize(records)
    print(f"{'hop at (pi)':>12s} {'cycles':>7s} {'fell':>5s} {'share':>6s}")
    for b, c in s["by_hop_phase_pi"].items():
        print(f"{b:>12s} {c['cycles']:7d} {c['fell']:5d} {c['fell'] / c['cycles']:6.2f}")
    print(f"{'cycle':>12s} {'cycles':>7s} {'fell':>5s}")
    for b, c in s["by_cycle"].items():
        print(f"{b:>12s} {c['cycles']:7d} {c['fell']:5d}")
    if window:
        names = [n for n in (records[0] if records else {}) if n not in ("trial", "cycle", "hop", "fell")]
        pre = precursors(records, names)
        print(f"precursors over [{window[0]}, {window[1]}) pi: {'field':>20s} {'fell mean (std)':>17s} "
              f"{'kept mean (std)':>17s}  cycles/fell by quartile (edges)")
        for n, v in pre.items():
            fm = "-" if v["fell_mean"] is None else f"{v['fell_mean']:+.3f} ({v['fell_std']:.3f})"
            km = "-" if v["kept_mean"] is None else f"{v['kept_mean']:+.3f} ({v['kept_std']:.3f})"
            qs = " ".join(f"{c['cycles']}/{c['fell']}" for c in v["by_quartile"])
            print(f"{'':>37s}{n:>20s} {fm:>17s} {km:>17s}  {qs} ({' '.join(f'{e:+.2f}' for e in v['quartile_edges'])})")
        s["precursors"] = pre; s["precursor_window_pi"] = list(window)
    if prof:
        pr = profile(loaded, a.feet, *prof)
        s["profile"] = pr; s["profile_pi"] = list(prof)
        for group, _ in PROFILE_GROUPS:
            g = pr[group]
            names = [n for n in g if n != "cycles"]
            print(f"profile, {group}: {g['cycles']} cycles")
            print(f"{'phase (pi)':>10s} " + " ".join(f"{n:>18s}" for n in names))
            for i, b in enumerate(pr["bins"]):
                print(f"{b:10.2f} " + " ".join(f"{g[n][i]:+18.3f}" for n in names))
    s["traces"] = a.traces; s["feet"] = a.feet
    print(json.dumps(s))
    return 0


if __name__ == "__main__":
    sys.exit(main())
