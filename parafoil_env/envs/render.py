"""Matplotlib rendering: 3-D trajectory, canopy and payload attitude, target and command."""

from __future__ import annotations

import math

import numpy as np

from parafoil_env import dynamics as dyn


class Renderer:
    def __init__(self, mode):
        import matplotlib

        if mode == "rgb_array":
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        self.mode = mode
        self.plt = plt
        self.fig = plt.figure(figsize=(6.4, 4.8), dpi=80)
        self.ax = self.fig.add_subplot(projection="3d")
        self.path = []

    def clear(self):
        self.path = []

    def record(self, engine):
        self.path.append(engine.sim.X[0, :3].copy())

    def draw(self, engine):
        sim, task = engine.sim, engine.task
        x = sim.X[0]
        ax = self.ax
        ax.clear()
        path = np.array(self.path)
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
        if task.name == "heading":
            cmd = engine.TASK[0, 0]
            ax.plot([c[0], c[0] + 30 * math.cos(cmd)], [c[1], c[1] + 30 * math.sin(cmd)], [-c[2], -c[2]], "m--")
            title += f", command {math.degrees(cmd) % 360:.0f} deg"
        else:
            t = engine.TASK[0]
            radius = t[3]
            ang = np.linspace(0, 2 * math.pi, 60)
            ground = t[2] if task.name == "height_loss" else 0.0
            ax.plot(t[0] + radius * np.cos(ang), t[1] + radius * np.sin(ang), np.full(60, ground), "m-")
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
        self.plt.close(self.fig)
