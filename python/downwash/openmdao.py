"""`MovableLayout`, an OpenMDAO `ExplicitComponent`: a movable region's exact MLA optimum and
the HQ roll it needs, at one flight point of a sweep spec, as functions of the region.

Inputs ``y1``, ``y2`` (fractions of the semi-span) and ``c_mov`` (a chord fraction); options
``spec`` (a sweep spec: aircraft, HQ, limits, MLA), ``flight_point`` (from 1), ``dy_cp``
(metres) and ``weights`` (``(w_hinge, w_rbm)``, the spec's first weighting by default).
Outputs: ``objective`` (the sweep's row objective, Eqs. 13-14), ``rbm_ratio`` (the MLA
optimum's root bending moment over the clean wing's), ``hinge_all_nm`` (roll and pull
together) and ``hinge_roll_nm`` (the HQ roll): what ``downwash sweep``'s row of the layout
reports, taken at the vertices of the HQ and MLA optima rather than the interior-point
solutions near them (up to 1e-6 of themselves apart), so that they are smooth to rounding
between the switches of the active sets.

The partials are the optima's sensitivities: each program is solved once, and at a moved region
the optimum is the point of the program built there on which the same rows are equalities,
with central differences (option ``step``) of the programs' data only. For the objective this
is the envelope theorem; the other outputs follow the optimum itself. The number of spanwise
control points, ``round((y2 - y1) b / dy_cp) + 1``, changes the programs' shape: keep
``y2 - y1`` within one band (as ``downwash sweep``'s refinement does) when optimising.
"""

import os

import numpy as np
import openmdao.api as om

from . import _core

_OUTPUTS = ("objective", "rbm_ratio", "hinge_all_nm", "hinge_roll_nm")
_INPUTS = ("y1", "y2", "c_mov")


class MovableLayout(om.ExplicitComponent):
    """A movable region's MLA optimum and HQ roll at one flight point (see the module docs)."""

    def initialize(self):
        self.options.declare("spec", types=(str, os.PathLike), desc="sweep spec (TOML)")
        self.options.declare("flight_point", types=int, desc="flight point, from 1")
        self.options.declare("dy_cp", types=float, default=3.0, desc="control-point spacing [m]")
        self.options.declare("weights", default=None, allow_none=True, desc="(w_hinge, w_rbm)")
        self.options.declare("step", types=float, default=1e-6, desc="step of the data differences")

    def setup(self):
        self._layout = _core.Layout(os.fspath(self.options["spec"]), self.options["flight_point"])
        weights = self.options["weights"]
        self._weights = tuple(
            map(float, weights if weights is not None else self._layout.weights[0])
        )
        for name, start in zip(_INPUTS, (0.2, 0.8, 0.25)):
            self.add_input(name, val=start)
        self.add_output("objective", val=0.0)
        self.add_output("rbm_ratio", val=1.0)
        self.add_output("hinge_all_nm", val=0.0, units="N*m")
        self.add_output("hinge_roll_nm", val=0.0, units="N*m")
        self.declare_partials(list(_OUTPUTS), list(_INPUTS))

    def _region(self, inputs):
        return (*(float(inputs[name][0]) for name in _INPUTS), self.options["dy_cp"])

    def compute(self, inputs, outputs):
        values = self._layout.evaluate(self._region(inputs), self._weights)
        if values is None:
            raise om.AnalysisError(f"no MLA optimum at y1, y2, c_mov = {self._region(inputs)[:3]}")
        for name, value in zip(_OUTPUTS, values):
            outputs[name] = value

    def compute_partials(self, inputs, partials):
        jacobian = self._layout.jacobian(self._region(inputs), self._weights, self.options["step"])
        if jacobian is None:
            raise om.AnalysisError(f"no derivatives at y1, y2, c_mov = {self._region(inputs)[:3]}")
        jacobian = np.asarray(jacobian)
        for o, output in enumerate(_OUTPUTS):
            for k, name in enumerate(_INPUTS):
                partials[output, name] = jacobian[o, k]
