"""Reasoning over one timestep's ABox: the SWRL rules, the SPARQL candidate query, the cost map.

The OWL reasoners (HermiT, Pellet) run on Java through :mod:`affordnav.reasoning.java`.
"""
