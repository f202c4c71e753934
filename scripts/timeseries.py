"""Reading munsat-run's CSV time series (shared by scripts/plot_run.py and scripts/plot_paper.py)."""
import csv


def read_series(path):
    """The CSV's columns as lists (numbers as float, the stage_type names as str).

    A resumed run appends the rows after its checkpoint, so rows between the checkpoint and the
    interruption appear twice: a row whose step does not exceed the previous one (in the same
    stage type) replaces the earlier rows from that step on.
    """
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    kept = []
    for r in rows:
        s = float(r["step"])
        while kept and float(kept[-1]["step"]) >= s and r["stage_type"] == kept[-1]["stage_type"]:
            kept.pop()
        kept.append(r)
    cols = {k: [] for k in (kept[0] if kept else {})}
    for r in kept:
        for k, v in r.items():
            try:
                cols[k].append(float(v))
            except (TypeError, ValueError):
                cols[k].append(v)
    return cols
