"""The CSV tables FlowCalib writes (predictions.csv, detect's timeline.csv) as columns."""
import csv

import numpy as np

from ._flowcalib import Error


def columns(csv_file, empty_is_nan=False):
    """A table as {column: numpy array}: float64 where every value is a number ("nan"
    included; with `empty_is_nan` an empty cell too: a timeline's unobservable axis), str
    otherwise; a pandas DataFrame when pandas is importable."""
    with open(csv_file, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise Error(f"{csv_file}: empty, not a table")
    header, body = rows[0], rows[1:]
    out = {}
    for i, name in enumerate(header):
        values = [r[i] for r in body]
        try:
            out[name] = np.array([float("nan") if empty_is_nan and v == "" else float(v) for v in values], dtype=np.float64)
        except ValueError:
            out[name] = np.array(values, dtype=str)
    try:
        import pandas
    except ImportError:
        return out
    return pandas.DataFrame(out)
