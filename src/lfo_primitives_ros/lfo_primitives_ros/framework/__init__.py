"""The task-generic framework of the paper: the primitive database, selection and sub-goals.

Nothing here knows a task: a task supplies its primitive kinds, its state vector and its
controllers; the maze's live in ``lfo_primitives_ros.maze``.
"""
