"""The air hockey task: the humanoid's model, its joint controller's protocol and its arm driver core.

Everything here is specific to hockey; the framework modules never import it.
"""
