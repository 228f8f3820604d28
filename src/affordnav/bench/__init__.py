"""The paper's benchmark, reproduced seed for seed, and taken past the paper.

Modules: ``profiles`` (what a run may vary: ``paper``, ``affordnav``, one-fix variants),
``paper`` (the reference's environment generator), ``varied`` (larger maps with corridors,
rooms, doors, multi-cell objects), ``methods`` (ontology-guided reasoning in memory and the
semantic-only baseline), ``pipeline`` (the same through ``affordnav.explanation.explainer``),
``oracle`` (the independent ground truth by replanning), ``joint_method`` (two-change explanations),
``metrics``, ``experiments`` (main / clutter / noise / varied per seed), ``runner`` (parallel
seeds), ``dask_runner`` (the same on Dask distributed), ``outputs`` (CSV/JSON files),
``plots`` (PNG figures).
"""
