#!/usr/bin/env python
"""One markdown row per checkpoint from compare_evals.py's outputs (issue 11: RESULTS' tables, none typed by hand).

  python scripts/eval_table.py --prefix session31 [--ref hop50_5400] [--hard_ref hardp_5400] [--seeds 0 1]

For every name N with ``docs/results/<prefix>_compare_<ref>_vs_N_seed<S>.txt`` for all --seeds (the protocol,
paired with the reference) the row holds: the kept trials per seed and in all, the sign test's p per seed, the
same under the hard protocol (``<prefix>_compare_<hard_ref>_vs_hardp_N_seed<S>.txt``, blank where it is missing),
the falls in PUSHING, the mean push speed and the mean error (the protocol's, B's paired means), and the seeds
pooled (session 45): the reference's kept trials and the checkpoint's over all --seeds, the trials kept by one
alone (reference only / checkpoint only) and the sign test on those sums.  The last line of each compare file
is its JSON summary (compare_evals.py).

  python scripts/eval_table.py --prefix session50 --ref xcmd_6800 --seeds 0 1 2 3 --fields speed_mount_start

--fields (session 50) adds a column per named paired field of compare_evals.py (speed_mount_start,
mean_speed_pushing, ...): its means over the seeds pooled by their paired trials, the reference's / the
checkpoint's ("0.881 / 0.875 (234)": session 49's pushcap 6900 against xcmd 6800, both over the same 234
trials); a field a summary lacks is an error that names it and the file.
"""
import argparse
import glob
import json
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))

from compare_evals import sign_test  # noqa: E402


def load_summary(path: str) -> dict:
    """The JSON summary on the last line of a compare_evals.py output file."""
    with open(path) as f:
        lines = [line for line in f.read().splitlines() if line.strip()]
    if not lines:
        raise ValueError(f"{path} is empty: not a compare_evals.py output")
    try:
        summary = json.loads(lines[-1])
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: its last line is not compare_evals.py's JSON summary ({e})") from None
    if not isinstance(summary, dict) or "total" not in summary:
        raise ValueError(f"{path}: its last line has no 'total' (not compare_evals.py's JSON summary)")
    return summary


def field_mean(summary: dict, name: str) -> float | None:
    return next((f["mean_b"] for f in summary.get("fields", []) if f["field"] == name), None)


def pooled_field(summaries: list[dict], files: list[str], name: str) -> str:
    """A paired field's means over the seeds, each seed weighted by its paired trials (compare_evals.py's
    ``fields``: trials, mean_a, mean_b): the reference's / the checkpoint's over the same trials."""
    n = sa = sb = 0.0
    for s, path in zip(summaries, files):
        f = next((f for f in s.get("fields", []) if f["field"] == name), None)
        if f is None:
            known = ", ".join(f["field"] for f in s.get("fields", [])) or "none"
            raise ValueError(f"{path} has no paired field '{name}' (its fields: {known})")
        n += f["trials"]
        sa += f["trials"] * f["mean_a"]
        sb += f["trials"] * f["mean_b"]
    return f"{sa / n:.3f} / {sb / n:.3f} ({int(n)})" if n else "no trials"


def window_falls(summary: dict, name: str) -> int | None:
    return next((w["fell_b"] for w in summary.get("windows", []) if w["window"] == name), None)


def fmt_p(p: float) -> str:
    return "< 0.0001" if p < 1e-4 else f"{p:.2g}"


def counts_cell(summaries: list[dict]) -> tuple[str, str]:
    kept = [s["total"]["kept_b"] for s in summaries]
    return (" / ".join(map(str, kept)) + f" ({sum(kept)})",
            " / ".join(fmt_p(s["total"]["p_sign"]) for s in summaries))


def pooled_cell(summaries: list[dict]) -> str:
    """The seeds pooled: kept by the reference / by the checkpoint (reference only / checkpoint only, sign test p)."""
    keys = ("kept_a", "kept_b", "a_only", "b_only")
    if not all(k in s["total"] for s in summaries for k in keys):
        return ""
    ka, kb, ao, bo = (sum(s["total"][k] for s in summaries) for k in keys)
    return f"{ka} / {kb} ({ao} / {bo}, p {fmt_p(sign_test(ao, bo))})"


def per_seed(summaries: list[dict], get, fmt: str) -> str:
    vals = [get(s) for s in summaries]
    return " / ".join("" if v is None else format(v, fmt) for v in vals)


def rows(results: str, prefix: str, ref: str, hard_ref: str, seeds: list[int],
         fields: tuple[str, ...] = ()) -> list[str]:
    pat = re.compile(rf"^{re.escape(prefix)}_compare_{re.escape(ref)}_vs_(.+)_seed(\d+)\.txt$")
    names = sorted({m.group(1) for f in glob.glob(os.path.join(results, f"{prefix}_compare_{ref}_vs_*_seed*.txt"))
                    if (m := pat.match(os.path.basename(f)))})
    out = []
    for name in names:
        files = [os.path.join(results, f"{prefix}_compare_{ref}_vs_{name}_seed{s}.txt") for s in seeds]
        if not all(os.path.isfile(f) for f in files):
            continue
        prot = [load_summary(f) for f in files]
        hard_files = [os.path.join(results, f"{prefix}_compare_{hard_ref}_vs_hardp_{name}_seed{s}.txt") for s in seeds]
        hard = ("", "")
        if all(os.path.isfile(f) for f in hard_files):
            hard = counts_cell([load_summary(f) for f in hard_files])
        kept, p = counts_cell(prot)
        out.append(f"| {name} | {kept} | {p} | {hard[0]} | {hard[1]} "
                   f"| {per_seed(prot, lambda s: window_falls(s, 'pushing'), 'd')} "
                   f"| {per_seed(prot, lambda s: field_mean(s, 'mean_speed_pushing'), '.2f')} "
                   f"| {per_seed(prot, lambda s: field_mean(s, 'error'), '.2f')} | {pooled_cell(prot)} |"
                   + "".join(f" {pooled_field(prot, files, f)} |" for f in fields))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--prefix", required=True, help="the files' session prefix, e.g. session31")
    ap.add_argument("--ref", default="hop50_5400", help="the protocol's reference name in the file names")
    ap.add_argument("--hard_ref", default="hardp_5400", help="the hard protocol's reference name")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    ap.add_argument("--results", default=os.path.join(ROOT, "docs", "results"))
    ap.add_argument("--fields", nargs="+", default=[], metavar="FIELD",
                    help="paired fields of compare_evals.py pooled over the seeds, one column each (e.g. speed_mount_start)")
    a = ap.parse_args(argv)
    try:
        table = rows(a.results, a.prefix, a.ref, a.hard_ref, a.seeds, tuple(a.fields))
    except ValueError as e:
        sys.exit(f"eval_table.py: {e}")
    if not table:
        sys.exit(f"no {a.prefix}_compare_{a.ref}_vs_<name>_seed<S>.txt for seeds {a.seeds} in {a.results}")
    print("| checkpoint | protocol | p | hard protocol | p | falls in PUSHING (protocol) | push speed (m/s) | error "
          f"| seeds pooled: {a.ref} / it (discordant, p) |" + "".join(f" {f}: {a.ref} / it (trials) |" for f in a.fields))
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |" + " --- |" * len(a.fields))
    print("\n".join(table))
    return 0


if __name__ == "__main__":
    sys.exit(main())
