"""The marble maze task: its layout, its motor board's protocol and driver core, its primitives.

Everything here is specific to the maze; the framework modules (database, selection, sub-goals,
controllers' gating) never import it.
"""
