"""Matplotlib rendering of sub-environment 0: 3-D trajectory, canopy and payload attitude, the task's overlay.

`rgb_array` draws on a bare `matplotlib.figure.Figure` (no pyplot registry: nothing
accumulates when envs are dropped unclosed); `human` uses a pyplot window.
"""

from __future__ import annotations

import math

import numpy as np

from parafoil_env import dynamics as dyn


class Renderer:
    def __init__(self, mode):
        self.mode = mode
        if mode == "human":
            import matplotlib.pyplot as plt

            self.plt = plt
            self.fig = plt.figure(figsize=(6.4, 4.8), dpi=80)
        else:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            self.plt = None
            self.fig = Figure(figsize=(6.4, 4.8), dpi=80)
            FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_subplot(projection="3d")
        self.path = []

    def clear(self):
        self.path = []

    def record(self, engine):
        self.path.append(engine.sim.X[0, :3].copy())

    def draw(self, engine):
        sim = engine.sim
        x = sim.X[0]
        ax = self.ax
        ax.clear()
        path = np.array(self.path if self.path else [x[:3]])
        ax.plot(path[:, 0], path[:, 1], -path[:, 2], lw=1.0, color="tab:blue")
        tb = np.reshape(dyn.attitude(x[3], x[4], x[5])[0], (3, 3))
        tp = np.reshape(dyn.attitude(x[6], x[7], x[8])[0], (3, 3))
        p = sim.P[0]
        c = x[:3]
        payload = c + tb.T @ np.array([0.0, 0.0, p[dyn.RB]])
        canopy = c + tp.T @ np.array([p[dyn.RCPX], 0.0, p[dyn.RCPZ]])
        span = tp.T @ np.array([0.0, p[dyn.SPAN] / 2, 0.0])
        nose = tp.T @ np.array([p[dyn.CHORD] / 2, 0.0, 0.0])
        for a, b, style in ((c, canopy, "k-"), (c, payload, "k-"), (canopy - span, canopy + span, "r-"),
                            (canopy, canopy + nose, "g-")):
            ax.plot([a[0], b[0]], [a[1], b[1]], [-a[2], -b[2]], style, lw=2)
        ax.scatter([payload[0]], [payload[1]], [-payload[2]], color="k", s=20)
        title = f"t = {sim.t[0]:.1f} s, h = {-x[2]:.0f} m"
        overlay = engine.task.overlay(engine.task_values(0))
        if "heading" in overlay:
            cmd = overlay["heading"]
            ax.plot([c[0], c[0] + 30 * math.cos(cmd)], [c[1], c[1] + 30 * math.sin(cmd)], [-c[2], -c[2]], "m--")
            title += f", command {math.degrees(cmd) % 360:.0f} deg"
        if "circle" in overlay:
            north, east, height, radius = overlay["circle"]
            ang = np.linspace(0, 2 * math.pi, 60)
            ax.plot(north + radius * np.cos(ang), east + radius * np.sin(ang), np.full(60, height), "m-")
        ax.set_xlabel("north (m)")
        ax.set_ylabel("east (m)")
        ax.set_zlabel("height (m)")
        ax.set_title(title, fontsize=9)
        self.fig.canvas.draw()
        if self.mode == "human":
            self.plt.pause(0.001)
            return None
        return np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy()

    def close(self):
        if self.plt is not None:
            self.plt.close(self.fig)
        self.fig = self.ax = None
