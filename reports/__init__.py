"""Reports on the model and its controllers: the paper reproduction (`python -m reports.paper`) and
the bifurcation study (`python -m reports.bifurcation`). The top layer: they use the model,
the analysis and the NDI baselines, and nothing below imports them."""
