"""Camera obstacle detection for live replanning (thesis ch. 4, "Real time obstacle avoidance").

detection (HSV threshold, morphology, regions), calibration (four table points, the 500 x 800
top view, eq. 4.4-4.5), locate (regions to obstacles in mm), tracking (identities, velocity,
appear/disappear), sources (camera, video, image folder), render (synthetic frames with a
known truth), annotate (the thesis's yellow circle and top view), follow (the live loop).
"""
import cv2

try:  # OpenCV's own warnings (a file it cannot open) would add lines to our one-line errors
    cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_ERROR)
except AttributeError:
    pass
