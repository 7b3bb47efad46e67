"""Eq. 4-5 as corrected: the principal orientation from second-order central moments."""

import cv2
import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from perception.matching_thesis import _orientation


@given(st.floats(-44, 44), st.integers(30, 60), st.integers(5, 20))
def test_principal_orientation_of_a_rotated_ellipse(angle_deg, major, minor):
    img = np.zeros((201, 201), np.uint8)
    # OpenCV's ellipse angle turns clockwise as displayed, i.e. towards +y in image coordinates
    cv2.ellipse(img, (100, 100), (major, minor), angle_deg, 0, 360, 1, -1)
    m = cv2.moments(img)
    theta = np.degrees(_orientation(m["mu20"], m["mu02"], m["mu11"]))
    assert abs(theta - angle_deg) < 1.5
