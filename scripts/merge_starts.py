#!/usr/bin/env python
"""Join snapshot-start files (scripts/record_starts.py) into one, for env.snapshot_start.file (issue 11).

Every state of every input is kept, in the order given; each start is drawn uniformly from the joined
rows, so a file's share of the starts is its share of the rows.  The inputs must hold the same arrays
(a file with x_int joined to one without would leave restore_x_int nothing to restore for some rows):
a mismatch is an error naming the files and the arrays.  The output's meta records each input's path,
row count and meta.

  python scripts/merge_starts.py resources/starts/prehop_protocol_cmd_lean_wip.npz /tmp/corner.npz \\
      --out resources/starts/prehop_corner_lean_wip.npz

The last line of stdout is a JSON summary (rows per input and in all).
"""
import argparse
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.envs.snapshots import load_snapshots, resolve_snapshot_file, save_snapshots  # noqa: E402


def read_meta(path: str) -> dict:
    """The file's meta (JSON written by save_snapshots); {} where it has none; ValueError where it is not JSON."""
    with np.load(path, allow_pickle=False) as z:
        if "meta" not in z.files:
            return {}
        try:
            return json.loads(str(z["meta"]))
        except json.JSONDecodeError as e:
            raise ValueError(f"{path!r}: its meta is not JSON ({e})") from None


def merge(paths: list[str]) -> tuple[dict, dict]:
    """The joined states and their meta; ValueError naming the problem."""
    if len(paths) < 2:
        raise ValueError(f"merge_starts needs at least two files, got {len(paths)}")
    loaded = []
    for p in paths:
        path = resolve_snapshot_file(p)
        loaded.append((p, load_snapshots(path), read_meta(path)))
    keys = set(loaded[0][1])
    for p, s, _ in loaded[1:]:
        if set(s) != keys:
            raise ValueError(f"{p!r} holds arrays {sorted(set(s))}, {loaded[0][0]!r} {sorted(keys)}: "
                             f"the files differ in {sorted(keys ^ set(s))}")
    states = {k: np.concatenate([s[k] for _, s, _ in loaded], axis=0) for k in loaded[0][1]}
    meta = {"merged": [{"file": p, "rows": int(len(s["phase"])), "meta": m} for p, s, m in loaded]}
    return states, meta


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+", help="snapshot files (.npz of record_starts.py), two or more")
    ap.add_argument("--out", required=True, help="the .npz to write")
    a = ap.parse_args(argv)
    try:
        states, meta = merge(a.files)
    except ValueError as e:
        ap.error(str(e))
    save_snapshots(a.out, states, meta)
    print(json.dumps({"out": a.out, "rows": [m["rows"] for m in meta["merged"]], "total": len(states["phase"])}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
