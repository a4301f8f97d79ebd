"""Walking patterns: desired ZMP and support / region-of-trust timelines.

:mod:`zmpjax.gait.sagittal` (thesis §2.3.2: steps along x) and
:mod:`zmpjax.gait.frontal` (the ZMP alternating between the feet along y).
"""

from zmpjax.gait.checked import walking_pattern  # the sagittal pattern, arguments checked
from zmpjax.gait.sagittal import REGIONS, WalkingPattern, pattern_duration, step_table

__all__ = ["REGIONS", "WalkingPattern", "pattern_duration", "step_table", "walking_pattern"]
