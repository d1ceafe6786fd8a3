"""downwash: continuous B-spline movables on flexible wings, in Python.

The same Rust library as the ``downwash`` command, called in process: every function runs the
CLI's own command and returns what it writes, with JSON objects as dicts, lists of numbers as
numpy arrays, and lists of records (panels, stations, rows) as dicts of numpy columns. Names
and units are the CLI's JSON keys and CSV columns.

>>> import downwash
>>> aircraft = downwash.Aircraft.from_toml("sweeps/aircraft/uharw.toml")
>>> aircraft.aero(mach=0.78, alpha_deg=2.0)["CL_alpha"]      # doctest: +SKIP
>>> downwash.optimise("sweeps/paper.toml")["rbm_reduction_pct"]  # doctest: +SKIP

Errors are exceptions: bad input raises :class:`InputError` (a ``ValueError``) whose message is
the CLI's one-line error naming the file, the key and the value; anything else raises
:class:`DownwashError` (a ``RuntimeError``). Long calls release the GIL; on Ctrl-C a sweep
stops before its next batch (``resume=True`` goes on) and other calls finish their few seconds
of work before ``KeyboardInterrupt`` is raised.
The OpenMDAO component is in :mod:`downwash.openmdao` (``pip install ./python[openmdao]``).
"""

from ._core import DownwashError, InputError, __version__
from .aircraft import Aircraft, Basis, Region, read_net
from .studies import optimise, sweep

__all__ = [
    "Aircraft",
    "Basis",
    "DownwashError",
    "InputError",
    "Region",
    "__version__",
    "optimise",
    "read_net",
    "sweep",
]
