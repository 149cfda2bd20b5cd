#!/usr/bin/env python
"""Issue 11's criteria figures from the folders that scripts/eval_criteria.sh writes.

  python scripts/criteria_summary.py docs/results/session6_eval_8500 docs/results/session6_eval_9250

For each OUT_PREFIX (OUT_PREFIX_criteria/, _carving/, _pushing/; a missing one is skipped) prints one
JSON line; an evaluate.py folder of the protocol itself (one with a commands.csv, e.g. ``--save_trials
--out docs/results/session26_<run>_test_seed0``) is read as the criteria folder: per command of the
paper's protocol, trials without violation, error, cycles, feet on the deck in CARVING, left feet on
the ground in PUSHING and the CARVING yaw rate; carving alone and pushing alone, survivors and the yaw
rate or board speed.
"""
import argparse
import csv
import json
import os


def rows(folder):
    path = os.path.join(folder, "commands.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return list(csv.DictReader(f))


def num(x, nd=2):
    return None if x in ("", None) else round(float(x), nd)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("prefixes", nargs="+")
    a = p.parse_args(argv)
    for prefix in a.prefixes:
        out = {"prefix": prefix}
        crit = rows(prefix)                       # an evaluate.py folder of the protocol itself
        if crit is None:
            crit = rows(prefix + "_criteria")
        if crit is not None:
            out["criteria"] = [{"c": [float(r["c_v"]), float(r["c_omega"])],
                                "ok": int(r["trials"]) - int(r["violations"]), "of": int(r["trials"]),
                                "error": num(r["error"]), "cycles": num(r["cycles"], 1),
                                "feet_on_deck_carving": num(r["feet_on_deck_carving"]),
                                "left_feet_ground_pushing": num(r["left_feet_ground_pushing"]),
                                "yaw_rate_carving": num(r["mean_yaw_rate_carving"])} for r in crit]
            out["ok_total"] = sum(c["ok"] for c in out["criteria"])
            out["of_total"] = sum(c["of"] for c in out["criteria"])
        for name, key in (("carving", "mean_yaw_rate_carving"), ("pushing", "mean_speed_pushing")):
            rs = rows(f"{prefix}_{name}")
            if rs is not None:
                out[name] = [{"c": [float(r["c_v"]), float(r["c_omega"])], "ok": int(r["trials"]) - int(r["violations"]),
                              "of": int(r["trials"]), key: num(r[key]), "error": num(r["error"])} for r in rs]
        if len(out) == 1:
            p.error(f"no evaluation under {prefix}: none of {prefix}/, {prefix}_criteria/, _carving/, _pushing/ has a "
                    "commands.csv")
        print(json.dumps(out))


if __name__ == "__main__":
    main()
