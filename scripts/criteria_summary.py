#!/usr/bin/env python
"""Issue 11's criteria figures from the folders that scripts/eval_criteria.sh writes.

  python scripts/criteria_summary.py docs/results/session6_eval_8500 docs/results/session6_eval_9250

For each OUT_PREFIX (OUT_PREFIX_criteria/, _carving/, _pushing/; a missing one is skipped) prints one
JSON line; an evaluate.py folder of the protocol itself (one with a commands.csv, e.g. ``--save_trials
--out docs/results/session26_<run>_test_seed0``) is read as the criteria folder: per command of the
paper's protocol, trials without violation, error, cycles, feet on the deck in CARVING, left feet on
the ground in PUSHING and the CARVING yaw rate; carving alone and pushing alone, survivors and the yaw
rate or board speed.  --issue (session 45) adds one last JSON line over every command-seed of the
folders given (e.g. one checkpoint's protocol evaluations on seeds 0-9): how many meet each of issue 11's
criteria (at least 8 of 10 kept, error below 0.3, cycles >= 3, feet on the deck in CARVING >= 3.5, left feet
on the ground in PUSHING >= 0.3, the CARVING yaw rate with c_omega's sign where c_omega != 0) and each
figure's range, from the unrounded commands.csv values.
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


ISSUE_CRITERIA = (("kept_8_of_10", "kept", lambda v: v >= 8), ("error_below_0.3", "error", lambda v: v < 0.3),
                  ("cycles_3", "cycles", lambda v: v >= 3.0),
                  ("feet_on_deck_carving_3.5", "feet_on_deck_carving", lambda v: v >= 3.5),
                  ("left_feet_ground_pushing_0.3", "left_feet_ground_pushing", lambda v: v >= 0.3))


def issue_counts(crit_rows: list[dict]) -> dict:
    """Issue 11's criteria over command-seeds (commands.csv rows): how many meet each, each figure's range.
    A blank figure (every trial fell before the mode) meets nothing."""
    def val(r, key):
        if key == "kept":
            return float(int(r["trials"]) - int(r["violations"]))
        return None if r[key] in ("", None) else float(r[key])
    out = {"command_seeds": len(crit_rows)}
    for name, key, ok in ISSUE_CRITERIA:
        vals = [val(r, key) for r in crit_rows]
        out[name] = sum(v is not None and ok(v) for v in vals)
        present = [v for v in vals if v is not None]
        out[f"{key}_range"] = [min(present), max(present)] if present else None
    turning = [r for r in crit_rows if float(r["c_omega"]) != 0.0]
    with_sign = sum(r["mean_yaw_rate_carving"] not in ("", None)
                    and float(r["mean_yaw_rate_carving"]) * float(r["c_omega"]) > 0 for r in turning)
    out["yaw_sign"] = [with_sign, len(turning)]
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("prefixes", nargs="+")
    p.add_argument("--issue", action="store_true", help="a last line: issue 11's criteria over all command-seeds")
    a = p.parse_args(argv)
    pooled = []
    for prefix in a.prefixes:
        out = {"prefix": prefix}
        crit = rows(prefix)                       # an evaluate.py folder of the protocol itself
        if crit is None:
            crit = rows(prefix + "_criteria")
        if crit is not None:
            pooled += crit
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
    if a.issue:
        print(json.dumps({"issue11": issue_counts(pooled)}))


if __name__ == "__main__":
    main()
