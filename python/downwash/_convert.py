"""The CLI's outputs as Python values: JSON with numpy arrays, CSV as numpy columns.

A list of numbers (or a rectangular nest of them) becomes a float or int array; a list of
objects that share their keys (panels, stations, result rows) becomes a dict of columns, each
converted the same way; a column of strings becomes a numpy array of ``str``. An empty CSV cell
(a value the row does not have) is ``nan`` in a numeric column.
"""

import csv
import json
import math

import numpy as np

from . import _core


def cli(*argv, progress=None):
    """Runs ``downwash ARGV...`` in process; returns its standard output."""
    return _core.run([_argument(a) for a in argv], progress)


def cli_json(*argv):
    """Runs a command that prints one JSON object; returns it converted."""
    return arrays(json.loads(cli(*argv)))


def _argument(value):
    if isinstance(value, bool):
        raise TypeError("flags are passed by name, not as booleans")
    if isinstance(value, (float, np.floating)):
        # repr is the shortest text that reads back as the same double, as Rust parses it.
        return repr(float(value))
    if isinstance(value, np.integer):
        return str(int(value))
    return str(value)


def arrays(value):
    """JSON data with numpy arrays in place of lists (see the module's docs)."""
    if isinstance(value, dict):
        return {key: arrays(item) for key, item in value.items()}
    if isinstance(value, list):
        if value and all(isinstance(item, dict) for item in value):
            keys = list(value[0])
            if all(list(item) == keys for item in value):
                return {key: arrays([item[key] for item in value]) for key in keys}
            return [arrays(item) for item in value]
        return _array(value)
    return value


def _array(values):
    try:
        array = np.asarray(values)
    except ValueError:  # ragged
        return [arrays(item) for item in values]
    if array.dtype.kind in "biuf" or (array.dtype.kind == "U" and array.ndim == 1):
        return array
    return [arrays(item) for item in values]


def read_csv(path):
    """A CSV file the CLI wrote, as a dict of numpy columns."""
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    header, body = rows[0], rows[1:]
    return {name: _column([row[k] for row in body]) for k, name in enumerate(header)}


def _column(cells):
    if cells and all(cell in ("true", "false") for cell in cells):
        return np.asarray([cell == "true" for cell in cells])
    numbers = []
    for cell in cells:
        if cell == "":
            numbers.append(math.nan)
            continue
        try:
            numbers.append(int(cell) if _looks_integral(cell) else float(cell))
        except ValueError:
            return np.asarray(cells, dtype=str)
    if all(isinstance(n, int) for n in numbers):
        return np.asarray(numbers, dtype=np.int64)
    return np.asarray(numbers, dtype=np.float64)


def _looks_integral(cell):
    digits = cell[1:] if cell[:1] in "+-" else cell
    return digits.isdigit()
