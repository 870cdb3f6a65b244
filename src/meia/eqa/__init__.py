"""Embodied question answering: the eqa-v1 dataset (`meia.eqa.dataset`), what things are for
(`meia.eqa.affordances`) and the visibility record of its objects (`meia.eqa.visibility`).

Scenes themselves are built on the simulator side (`meia.sim.scenes.build_scene`).
"""
