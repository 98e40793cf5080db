"""Precision landing guidance on `Parafoil9DOF-LandingZone-v0` (design: docs/GUIDANCE.md).

Energy management in the manner of the T-approach (T. Jann, AIAA 2005-1642): home on an
energy-management point (EMP) downwind of the target (a final leg of `min_leg_m` to
`final_leg_m`, as long as the height allows), loiter around it while
there is more height than the final approach needs, then fly the final approach into the
wind. The loiter (or the way to it) is left as soon as one more loop would leave the canopy
below the final's planned glide (with the turn onto it), so that the final starts with at most
one loop of excess height. On final the symmetric brake controls the glide slope. Above
`predict_below_m` it is the pre-stall brake whose ground glide ratio (from the model's glide polar
and the wind estimate) carries the canopy to the target, planned at `plan_brake` so that the brake
can both stretch and steepen the glide; below, it is found by shooting: the nominal 9-DOF model
flown to the ground with each candidate brake held and the flare (`baselines.touchdown`), so that
the pitch response to a brake change and the flare's travel are in the plan. Height beyond what
full pre-stall brake can burn is burnt by S-turns (course offsets of up to `s_turn_deg`,
alternating every `s_turn_period_s`). The heading loop (NDI, `baselines.ndi`) flies ground
courses, crab-corrected for the wind. At `flare_height_m` of payload height the brakes go to
`flare_brake` (the flare); with `flare_timing="model"` that height is chosen in the speed-up by
shooting too: the candidate flare height whose predicted touchdown is slowest (docs/GUIDANCE.md
measures both). With `plant="identified"` it plans with the plant it identifies in flight
(`baselines.plant_identification`) from a bank over `plant_ranges`; NDI keeps the nominal model.
"""

from __future__ import annotations

import math

import numpy as np

from baselines.glide_polar import glide_polar
from baselines.plant_identification import PlantBank, PlantIdentifier
from baselines.policies import EnginePolicy, downwind_direction, heading_for_course, orbit_heading
from baselines.touchdown import TouchdownPredictor
from parafoil_env.envs.core import rotate_heading

HOMING, LOITER, FINAL, FLARE = range(4)
PHASES = ("homing", "loiter", "final", "flare")
THROUGH_MAX = math.radians(179.0)     # the largest heading error handed to the loop (keeps its sign)


class PrecisionLandingPolicy(EnginePolicy):
    """Energy management, glide-slope control on a final into the wind, and a flare.

    `wind`: "estimated" (from the sensors' wind triangle) or "oracle" (the environment's
    steady wind: an upper reference). `flare_height_m=None` switches the flare off; otherwise it is
    the flare height planned for, and the flare's with `flare_timing="fixed"`."""

    def __init__(self, env, variant="best", wind="estimated", final_leg_m=200.0, min_leg_m=120.0, loiter_radius_m=40.0,
                 plan_brake=0.5, turn_rate=0.26, turn_sink=5.7, margin_m=10.0, flare_height_m=6.0,
                 flare_brake=1.0, flare_lead_m=0.0, capture_m=25.0, loiter_rate=0.2, align_deg=30.0,
                 s_turn_deg=60.0, s_turn_period_s=12.0, turn_radius_m=33.0, efficiency_tau_s=8.0,
                 gust_penalty=0.11, speed_up_m=25.0, predict_below_m=150.0, predict_period_s=1.0,
                 predict_gust_scale=2.0, flare_timing="model", flare_search_m=(2.0, 10.0, 0.25), flare_period_s=0.25,
                 plant="nominal", plant_ranges=None, bank_size=64):
        identified = plant == "identified"
        if identified != (plant_ranges is not None):
            raise ValueError("plant='identified' needs plant_ranges (and plant_ranges needs plant='identified')")
        super().__init__(env, variant, wind, "nominal" if identified else plant)
        self.final_leg_m, self.min_leg_m = final_leg_m, min_leg_m
        self.loiter_radius_m, self.plan_brake = loiter_radius_m, plan_brake
        self.turn_rate, self.turn_sink, self.margin_m = turn_rate, turn_sink, margin_m
        self.flare_height_m, self.flare_brake, self.flare_lead_m = flare_height_m, flare_brake, flare_lead_m
        self.speed_up_m = speed_up_m            # below this payload height: zero brake before the flare
        self.capture_m, self.loiter_rate, self.align = capture_m, loiter_rate, math.radians(align_deg)
        self.s_turn, self.s_turn_period_s = math.radians(s_turn_deg), s_turn_period_s
        self.turn_radius_m = turn_radius_m
        n = self.engine.n
        self.phase = np.full(n, HOMING)
        self.downwind = np.zeros((n, 2))
        self.final_course = np.zeros(n)
        self.efficiency = np.ones(n)            # measured / polar ground glide ratio in straight flight
        self.efficiency_gain = min(1.0, self.engine.dt / efficiency_tau_s)
        self._efficiency = 1.0
        self.gust_penalty = gust_penalty        # expected glide loss per m/s of gust RMS (turbulence margin)
        self.leg = np.full(n, final_leg_m)
        self.aligned = np.zeros(n, dtype=bool)     # on final: has reached the final course once
        self.returning = np.zeros(n, dtype=bool)   # sent back from the final: fly through the EMP
        # below `predict_below_m` the final's brake comes from shooting the nominal model to the ground
        self.predict_below_m, self.predict_every = predict_below_m, max(1, round(predict_period_s / self.engine.dt))
        self._planning = {}
        self.polar, self.predictor = self._planning_for(self.engine.sim.model)
        self.row_planning = [(self.polar, self.predictor)] * n      # per row: its own plant's, when known
        self.planned_brake = np.full(n, math.nan)
        self.planned_progress = np.ones(n)
        self.predict_gust_scale = predict_gust_scale
        self.final_steps = np.zeros(n, dtype=int)
        if flare_timing not in ("model", "fixed"):
            raise ValueError(f"flare_timing must be 'model' or 'fixed', got {flare_timing!r}")
        if flare_timing == "model" and flare_height_m is not None and speed_up_m < flare_search_m[1]:
            raise ValueError(f"a model-timed flare needs a speed-up ({speed_up_m} m) above the highest flare "
                             f"height searched ({flare_search_m[1]} m)")
        self.timed_flare = flare_timing == "model" and flare_height_m is not None
        lo, hi, step = flare_search_m
        self.flare_heights = np.arange(lo, hi + 0.5 * step, step)
        self.flare_every = max(1, round(flare_period_s / self.engine.dt))
        self.flare_at = np.full(n, self.predictor.flare_height_m)     # -1 without a flare
        self.identifier = (PlantIdentifier(PlantBank(self.engine.sim.model, plant_ranges, bank_size), n, self.engine.dt)
                           if identified else None)

    def _planning_for(self, model):
        """(glide polar, touchdown predictor) of a model, cached by its parameters."""
        if model.params not in self._planning:
            polar = glide_polar(model)
            self._planning[model.params] = polar, TouchdownPredictor(
                model, self.engine.sim.rates, polar.brakes[::2], self.flare_height_m, self.flare_brake, self.speed_up_m)
        return self._planning[model.params]

    def start_episode(self, i):
        if self.plant_known:
            self.row_planning[i] = self._planning_for(self.engine.sim.row_models[i])
        if self.identifier is not None:
            self.identifier.restart(i)
            self.row_planning[i] = self.polar, self.predictor = self._planning_for(self.engine.sim.model)
        self.phase[i] = HOMING
        self.efficiency[i] = 1.0
        self.leg[i] = self.final_leg_m
        self.returning[i] = False
        self.planned_brake[i] = math.nan
        self.flare_at[i] = self.predictor.flare_height_m

    def _time_flare(self, i, x, wind, height):
        """In the speed-up, every `flare_period_s`: the flare height (of those searched, at most the
        current height) whose predicted touchdown has the least vertical speed."""
        if self.final_steps[i] % self.flare_every == 0:
            heights = self.flare_heights[self.flare_heights < height]
            if heights.size:
                vz = self.predictor.flare_timing(x, self.engine.sim.B[i], wind, heights)[:, 3]
                if np.isfinite(vz).any():
                    self.flare_at[i] = float(heights[np.nanargmin(vz)])
        self.final_steps[i] += 1

    def _predicted_brake(self, i, x, wind, target, course, gust_margin):
        """(brake, progress): the brake whose predicted touchdown (`TouchdownPredictor`, from the state
        turned onto the course's heading) lies on the target along the final course, interpolated
        between candidates; zero brake when all fall short; the steepest when all are long, with
        the fraction of its travel along the course that reaches the target (1 when not long); the
        predicted travel is scaled by `gust_margin` (`_gust_margin`). Re-planned every
        `predict_period_s`, held in between."""
        if self.final_steps[i] % self.predict_every == 0 or math.isnan(self.planned_brake[i]):
            airspeed_h = float(np.interp(self.engine.sim.B[i, 0], self.polar.brakes, self.polar.airspeed_h))
            psi = heading_for_course(course, wind, airspeed_h)
            air = x.copy()
            air[15:18] -= wind                                          # turn the air-relative velocity
            on_course = rotate_heading(air, math.remainder(psi - x[8], 2 * math.pi))
            on_course[15:18] += wind
            land = self.predictor(on_course, self.engine.sim.B[i], wind)
            # the travel along the course, less the turbulence margin (the gusts' expected glide loss)
            c, s = math.cos(course), math.sin(course)
            here = (x[0] - target[0]) * c + (x[1] - target[1]) * s
            along = here + gust_margin * ((land[:, 0] - x[0]) * c + (land[:, 1] - x[1]) * s)
            along = np.where(np.isnan(along), -np.inf, along)          # not reached: short
            brakes = self.predictor.brakes
            if along[0] <= 0.0:
                brake = 0.0
            elif along[-1] >= 0.0:
                brake = float(brakes[-1])
            else:
                k = int(np.argmax(along < 0.0))                         # first candidate that is short
                brake = float(brakes[k - 1] + (brakes[k] - brakes[k - 1]) * along[k - 1] / (along[k - 1] - along[k]))
            # too long even at the steepest brake: the fraction of its travel to keep (the S-turns' cos)
            self.planned_brake[i] = brake
            self.planned_progress[i] = min(max(-here / max(along[-1] - here, 1e-6), 0.0), 1.0)
        self.final_steps[i] += 1
        return self.planned_brake[i], self.planned_progress[i]

    def _gust_margin(self, gust_sigma):
        """The fraction of the predicted travel planned on: less `predict_gust_scale` times the glide
        the gusts are expected to cost (the turbulence margin), at least half of it."""
        return max(1.0 - self.gust_penalty * gust_sigma * self.predict_gust_scale, 0.5)

    def _ratio_at(self, brake, tailwind):
        """The ground glide ratio the current row can expect: the polar's times its learnt efficiency."""
        return float(np.interp(brake, self.polar.brakes, self.polar.glide_ratio(tailwind))) * self._efficiency

    def _learn_efficiency(self, i, x, wind):
        """In straight flight, low-pass the measured ground glide ratio over the polar's prediction for
        the brake and the wind estimate (turbulence and model errors show as an efficiency below 1)."""
        if abs(x[14]) > 0.05 or x[17] < 0.5:
            return
        brake = min(self.engine.sim.B[i, 0], self.polar.brakes[-1])
        speed_h = float(np.interp(brake, self.polar.brakes, self.polar.airspeed_h))
        sink = float(np.interp(brake, self.polar.brakes, self.polar.sink))
        predicted = math.hypot(speed_h * math.cos(x[8]) + wind[0], speed_h * math.sin(x[8]) + wind[1]) / sink
        made_good = math.hypot(x[15], x[16]) / x[17]
        ratio = min(max(made_good / max(predicted, 0.1), 0.5), 1.0)      # lift is not to be counted on
        self.efficiency[i] += self.efficiency_gain * (ratio - self.efficiency[i])

    def _flare_point(self, target, into_wind):
        """Where the flare starts: `flare_lead_m` short of the target along the final course."""
        return target[0] - self.flare_lead_m * into_wind[0], target[1] - self.flare_lead_m * into_wind[1]

    def controls(self, i, ctl):
        e = self.engine
        x, wind, target = e.sim.X[i], self.wind(i), e.target(i)
        height = e.metric("payload_height_m")[i]
        gust_sigma = self.estimator.gust_sigma(i)
        if self.identifier is not None:
            best = self.identifier.update(i, x, e.sim.B[i, 0], wind, gust_sigma)
            self.row_planning[i] = self._planning_for(self.identifier.bank.models[best])
        self.polar, self.predictor = self.row_planning[i]
        self._learn_efficiency(i, x, wind)
        self._efficiency = min(self.efficiency[i], 1.0 - self.gust_penalty * gust_sigma)
        gust_margin = self._gust_margin(gust_sigma)
        if self.phase[i] == HOMING and not self.returning[i]:    # the EMP is fixed from the loiter on
            self.downwind[i] = downwind_direction(x, target, wind, calm_m_s=0.5)
        down = self.downwind[i]
        into = (-down[0], -down[1])
        aim = self._flare_point(target, into)
        dn, de = aim[0] - x[0], aim[1] - x[1]
        dist = math.hypot(dn, de)
        course_to_aim = math.atan2(de, dn)
        tail = (wind[0] * dn + wind[1] * de) / max(dist, 1e-6)
        # height the final needs from here: the glide at the planned brake plus the turn onto the course
        turn = abs(math.remainder(course_to_aim - x[8], 2 * math.pi))
        flare = self.flare_height_m or 0.0
        glide = dist / max(self._ratio_at(self.plan_brake, tail), 0.3) + flare + self.margin_m
        # a turn onto the course: its extra sink, and the ground it loses (a half circle when reversing)
        turn_cost = (turn / self.turn_rate * (self.turn_sink - self.polar.sink[0])
                     + 2.0 * self.turn_radius_m * (1.0 - math.cos(0.5 * turn)) / max(self._ratio_at(0.0, tail), 0.3))
        # a loiter circle the canopy can hold downwind (ground speed / radius below `loiter_rate`), and
        # the height one loop of it costs
        speed = math.hypot(wind[0], wind[1])
        radius = max(self.loiter_radius_m, (self.polar.airspeed_h[0] + speed) / self.loiter_rate)
        loop_loss = 2.0 * math.pi * radius / self.polar.airspeed_h[0] * self.polar.sink[0] * 1.1
        # the EMP: a final leg as long as the height allows (min_leg_m to final_leg_m) on the way there,
        # fixed once loitering; via_emp is the height the way through it needs (there, a reversal, back)
        reversal = math.pi / self.turn_rate * (self.turn_sink - self.polar.sink[0]) + flare + self.margin_m
        back = max(self._ratio_at(self.plan_brake, -speed), 0.3)
        for _ in range(3 if self.phase[i] == HOMING else 1):
            emp = (target[0] + self.leg[i] * down[0], target[1] + self.leg[i] * down[1])
            en, ee = emp[0] - x[0], emp[1] - x[1]
            to_emp = math.hypot(en, ee)
            there = to_emp / max(self._ratio_at(0.0, (wind[0] * en + wind[1] * ee) / max(to_emp, 1e-6)), 0.3)
            if self.phase[i] == HOMING and not self.returning[i]:
                self.leg[i] = min(max((height - there - reversal) * back, self.min_leg_m), self.final_leg_m)
        via_emp = there + self.leg[i] / back + reversal
        # more height than full pre-stall brake and S-turns can burn on the way to the aim point
        too_high = height - flare - self.margin_m > dist / (max(self._ratio_at(self.polar.brakes[-1], tail), 0.3)
                                                          * math.cos(self.s_turn))
        # the least height the final needs (zero brake, the turn onto the course)
        lowest = dist / max(self._ratio_at(0.0, tail), 0.3) + flare + self.margin_m + turn_cost
        if self.flare_height_m is not None and height <= self.flare_at[i]:
            self.phase[i] = FLARE
        elif (self.phase[i] == HOMING and not self.returning[i] and height <= via_emp
              or self.phase[i] == LOITER and height - loop_loss <= glide + turn_cost and not too_high
              or self.phase[i] == LOITER and height - loop_loss <= lowest):
            self.phase[i] = FINAL
        elif self.phase[i] == FINAL and height > via_emp + self.margin_m and too_high:
            self.phase[i] = HOMING              # more height than S-turns can burn: back through the EMP
            self.returning[i] = True            # (latched: no final before the loiter, no chattering)
        elif self.phase[i] == HOMING and math.hypot(x[0] - emp[0], x[1] - emp[1]) < radius:
            self.phase[i] = LOITER
            self.returning[i] = False
        phase = self.phase[i]
        if phase != FINAL:
            self.aligned[i] = False
            self.planned_brake[i] = math.nan
            self.final_steps[i] = 0
        if phase == FLARE:
            delta_s, course = self.flare_brake, self.final_course[i]
        elif phase == FINAL:
            if dist > self.capture_m:               # close in, hold the course rather than chase the point
                self.final_course[i] = course_to_aim
            self.aligned[i] |= turn <= self.align   # on the course once: later offsets are S-turns
            # the last `speed_up_m` of height are flown at zero brake (speed for the flare to convert)
            speed_up = max(min(self.speed_up_m, height) - flare, 0.0)
            above = max(height - flare - speed_up - (0.0 if self.aligned[i] else turn_cost), 1.0)
            # the glide ratio to fly, the turbulence margin included (as the shooting's below)
            ratio = (max(dist - speed_up * self._ratio_at(0.0, tail), 0.0) / above / self.efficiency[i]
                     / gust_margin)
            turning = not self.aligned[i] and dist > self.capture_m or height <= self.speed_up_m
            if turning:
                delta_s = 0.0                   # turning onto the course, or gathering speed for the flare
            else:
                delta_s = self.polar.brake_for_ratio(ratio, tail) if dist > 1.0 else self.polar.brakes[-1]
            steepest = self._ratio_at(self.polar.brakes[-1], tail)
            course = self.final_course[i]
            progress = min(1.0, ratio / steepest) if steepest > 0.0 else 1.0
            if not turning and height <= self.predict_below_m:
                delta_s, progress = self._predicted_brake(i, x, wind, target, course, gust_margin)
            elif self.timed_flare and height <= self.speed_up_m:
                self._time_flare(i, x, wind, height)
            if progress < 1.0 and dist > self.capture_m:         # too high for the brake: S-turns
                # flying at an offset theta from the course, progress is cos(theta) of the path
                weave = min(math.acos(progress), self.s_turn)
                side = 1.0 if (e.sim.t[i] // self.s_turn_period_s) % 2 == 0 else -1.0
                course = course + side * weave
        elif phase == LOITER:
            delta_s, course = 0.0, orbit_heading(x, emp, radius, 0.05)
        else:
            delta_s, course = 0.0, math.atan2(emp[1] - x[1], emp[0] - x[0])
        airspeed_h = float(np.interp(min(delta_s, self.polar.brakes[-1]), self.polar.brakes, self.polar.airspeed_h))
        psi_cmd = heading_for_course(course, wind, airspeed_h)
        if phase == FINAL:
            psi_cmd = self._through_course(x[8], psi_cmd, heading_for_course(self.final_course[i], wind, airspeed_h))
        ctl.delta_s = delta_s
        return delta_s, ctl.command(x, psi_cmd=psi_cmd, wind=self.inversion_wind(i))

    @staticmethod
    def _through_course(psi, psi_cmd, psi_final):
        """The heading command that turns the canopy toward `psi_cmd` the way that passes through the
        final's heading `psi_final`, never round the back of it: an S-turn's reversal, or a canopy that
        overshot its offset, turns back across the course, where the shortest way (the heading loop's
        wrap) can flip to a full circle once the error passes 180 deg while the canopy still turns."""
        turn = math.remainder(psi_cmd - psi_final, 2 * math.pi) - math.remainder(psi - psi_final, 2 * math.pi)
        return psi + min(max(turn, -THROUGH_MAX), THROUGH_MAX)
