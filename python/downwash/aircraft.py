"""An aircraft model and a movable region: `downwash check`, `mesh`, `aero`, `trim`, `loads`
and `field`, in process.

Paths are kept as given and handed to the CLI, which resolves them as it does on the command
line (from the current folder). Control nets are numpy arrays ``net[i, l]``, ``i`` chordwise
from the hinge line and ``l`` spanwise from ``y1``, as the CLI's net CSV files number them; a
flaperon takes a pair ``(flap, aileron)``.
"""

import os
import tempfile

import numpy as np

from ._convert import cli, cli_json, read_csv


class Aircraft:
    """An aircraft model file (TOML), checked when it is opened."""

    def __init__(self, path):
        self.path = os.fspath(path)

    @classmethod
    def from_toml(cls, path):
        """Reads and checks the model at ``path``; raises :class:`downwash.InputError` if the
        CLI would refuse it."""
        aircraft = cls(path)
        aircraft.check()
        return aircraft

    def __repr__(self):
        return f"Aircraft({self.path!r})"

    def check(self):
        """What ``downwash check`` reports on the model (text)."""
        return cli("check", self.path)

    def mesh(self, full=False):
        """The vortex lattice (``downwash mesh``): ``{"model", "panels"}``, the panels as
        columns (``corners`` of shape ``(n, 4, 3)``, ``normal``, ``area``, ...)."""
        return cli_json("mesh", self.path, *(["--full"] if full else []))

    def aero(self, mach, alpha_deg, full=False):
        """Steady rigid aerodynamics (``downwash aero --json``)."""
        flags = ["--mach", float(mach), "--alpha-deg", float(alpha_deg), "--json"]
        return cli_json("aero", self.path, *flags, *(["--full"] if full else []))

    def trim(
        self,
        flight_point,
        manoeuvre,
        region=None,
        control_points=None,
        surface=None,
        roll_rate_deg_s=None,
        rigid=False,
        full=False,
        hinge_load=None,
    ):
        """Trims the flexible aircraft (``downwash trim --json``), with a movable region and its
        control net if given. ``manoeuvre`` is ``M0``, ``M1a``, ``M1b``, ``M2a``, ``M2b`` or
        ``roll`` (with ``roll_rate_deg_s``); ``surface`` is ``flap``, ``aileron`` or
        ``flaperon``."""
        argv = ["trim", self.path, "--flight-point", int(flight_point), "--manoeuvre", manoeuvre]
        if roll_rate_deg_s is not None:
            argv += ["--roll-rate-deg-s", float(roll_rate_deg_s)]
        if rigid:
            argv.append("--rigid")
        if full:
            argv.append("--full")
        if hinge_load is not None:
            argv += ["--hinge-load", hinge_load]
        if surface is not None:
            argv += ["--surface", surface]
        with tempfile.TemporaryDirectory(prefix="downwash-") as folder:
            argv += _movable_flags(region, control_points, surface, folder)
            argv.append("--json")
            return cli_json(*argv)

    def loads_envelope(self, gusts=False, rigid=False):
        """The limit-load envelope over the Table 5 manoeuvres and all flight points
        (``downwash loads``), as columns of its CSV."""
        with tempfile.TemporaryDirectory(prefix="downwash-") as folder:
            path = os.path.join(folder, "envelope.csv")
            argv = ["loads", self.path, "--out", path]
            argv += (["--gusts"] if gusts else []) + (["--rigid"] if rigid else [])
            cli(*argv)
            return read_csv(path)


class Region:
    """A movable region: ``y1``, ``y2`` (fractions of the semi-span), ``c_mov`` (a chord
    fraction) and ``dy_cp`` (the spanwise control-point spacing, metres)."""

    def __init__(self, y1, y2, c_mov, dy_cp):
        self.y1, self.y2, self.c_mov, self.dy_cp = map(float, (y1, y2, c_mov, dy_cp))
        self._aircraft = None
        self._lifting_surface = None

    @classmethod
    def parse(cls, text):
        """A region from the CLI's text, ``y1=0,y2=1,c_mov=0.2,dy_cp=3`` (as in ``results.csv``)."""
        values = dict(item.split("=", 1) for item in text.replace(" ", "").split(","))
        try:
            return cls(*(float(values[key]) for key in ("y1", "y2", "c_mov", "dy_cp")))
        except (KeyError, ValueError) as error:
            raise ValueError(f"region {text!r}: expected y1=..,y2=..,c_mov=..,dy_cp=..") from error

    def __str__(self):
        y1, y2, c_mov, dy_cp = (float(v) for v in (self.y1, self.y2, self.c_mov, self.dy_cp))
        return f"y1={y1!r},y2={y2!r},c_mov={c_mov!r},dy_cp={dy_cp!r}"

    def __repr__(self):
        return f"Region({self.y1!r}, {self.y2!r}, {self.c_mov!r}, {self.dy_cp!r})"

    def basis(self, aircraft, lifting_surface=None):
        """The region's basis matrix on ``aircraft``'s half lattice (``downwash field --basis``,
        paper Eq. 10). ``field`` then uses the same aircraft."""
        self._aircraft = _aircraft(aircraft)
        self._lifting_surface = lifting_surface
        argv = ["field", self._aircraft.path, "--region", str(self), "--basis"]
        return Basis(cli_json(*argv, *_surface_flag(lifting_surface)))

    def field(self, control_points, aircraft=None, surface="flap", lifting_surface=None):
        """The downwash of a control net on the lattice (``downwash field --json``): the
        covered panels as columns (``index``, ``u``, ``v``, ``coverage``, ``w``) and the
        spline's description. ``aircraft`` and ``lifting_surface`` default to those of the
        last :meth:`basis`."""
        if aircraft is None:
            aircraft, lifting_surface = self._aircraft, lifting_surface or self._lifting_surface
        else:
            aircraft = _aircraft(aircraft)
        if aircraft is None:
            raise TypeError("field needs an aircraft: pass aircraft= or call basis(aircraft) first")
        with tempfile.TemporaryDirectory(prefix="downwash-") as folder:
            flags = _movable_flags(self, control_points, surface, folder)
            flags += ["--surface", surface, *_surface_flag(lifting_surface), "--json"]
            return cli_json("field", aircraft.path, *flags)


class Basis:
    """A region's basis matrix: ``matrix[panel, c]`` with ``c = i + n_ctrl_u * l``, zero on
    panels the region does not cover, and the spline's degrees, counts and knots."""

    def __init__(self, data):
        self.data = data
        self.n_ctrl_u = int(data["n_ctrl_u"])
        self.n_ctrl_v = int(data["n_ctrl_v"])
        rows = data["rows"]
        self.matrix = np.zeros((int(data["n_panels"]), self.n_ctrl_u * self.n_ctrl_v))
        for panel, columns, values in zip(rows["panel"], rows["columns"], rows["values"]):
            self.matrix[panel, np.asarray(columns, dtype=int)] = values
        self.panels = np.asarray(rows["panel"], dtype=int)

    def __repr__(self):
        shape = f"{self.matrix.shape[0]} panels x {self.n_ctrl_u} x {self.n_ctrl_v}"
        return f"Basis({shape} control points)"

    def downwash(self, net):
        """``B`` times a net ``net[i, l]``: the downwash on every panel."""
        net = np.asarray(net, dtype=float)
        if net.shape != (self.n_ctrl_u, self.n_ctrl_v):
            raise ValueError(
                f"net of shape {net.shape}; the region has {(self.n_ctrl_u, self.n_ctrl_v)}"
            )
        return self.matrix @ net.reshape(-1, order="F")


def read_net(path):
    """A control net CSV the CLI wrote (``i,l,value``, or ``i,l,flap,aileron``) as an array
    ``net[i, l]`` (or a pair of them)."""
    columns = read_csv(path)
    i, l = columns["i"], columns["l"]
    names = [name for name in columns if name not in ("i", "l")]
    nets = []
    for name in names:
        net = np.full((int(i.max()) + 1, int(l.max()) + 1), np.nan)
        net[i, l] = columns[name]
        nets.append(net)
    return nets[0] if len(nets) == 1 else tuple(nets)


def _surface_flag(lifting_surface):
    return [] if lifting_surface is None else ["--lifting-surface", lifting_surface]


def _aircraft(aircraft):
    return aircraft if isinstance(aircraft, Aircraft) else Aircraft(aircraft)


def _movable_flags(region, control_points, surface, folder):
    """``--region`` and ``--control-points`` for the CLI: a net array is written as the CSV
    the CLI reads, a path is passed on."""
    if region is None:
        if control_points is not None:
            raise TypeError("control_points needs a region")
        return []
    flags = ["--region", str(region)]
    if control_points is None:
        return flags
    if isinstance(control_points, (str, os.PathLike)):
        return flags + ["--control-points", os.fspath(control_points)]
    path = os.path.join(folder, "net.csv")
    _write_net(path, control_points, surface or "flap")
    return flags + ["--control-points", path]


def _write_net(path, control_points, surface):
    if surface == "flaperon":
        flap, aileron = (np.asarray(net, dtype=float) for net in control_points)
        if flap.shape != aileron.shape:
            raise ValueError(f"flap net {flap.shape} and aileron net {aileron.shape} differ")
        nets, header = (flap, aileron), "i,l,flap,aileron"
    else:
        nets, header = (np.asarray(control_points, dtype=float),), "i,l,value"
    if nets[0].ndim != 2:
        raise ValueError(f"a control net is a 2-D array [i, l]; this one has shape {nets[0].shape}")
    lines = [header]
    n_u, n_v = nets[0].shape
    for l in range(n_v):
        for i in range(n_u):
            lines.append(",".join([str(i), str(l)] + [repr(float(net[i, l])) for net in nets]))
    with open(path, "w") as handle:
        handle.write("\n".join(lines) + "\n")
