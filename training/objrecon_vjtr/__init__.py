"""Learned VJTR (paper Sec. 2.3.2, Eq. (8)-(9)): per-object crops, the residual network that
estimates each pixel's depth and confidence, training and export to the `.vjtr` model file."""
