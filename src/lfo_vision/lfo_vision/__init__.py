"""Colour-blob vision for the learning-from-observation cells.

Home of the ``blob_tracker`` node (camera images to object states on ``/vision/<object>``) and the
``camera`` node (an OpenCV capture device published as ``/camera/image_raw``), so that the same
tracking code serves the marble maze and the air hockey table, in simulation and on the real cell.
"""
