"""Analytic controllers: NDI heading control (AIAA 2006-6130 Sec. VI) and guidance baselines."""
