"""Generated movements with ground truth: a style suite and long recordings (issue 11's acceptance material).

* :mod:`.bodies` -- three body proportions built from the default body's parts;
* :mod:`.arms` -- arm and leg poses from directions (the elbow as a hinge);
* :mod:`.timeline` -- timed targets written as closed super movements;
* :mod:`.gestures` -- one seeded builder per label (:data:`LABELS`), :func:`generate`;
* :mod:`.suite` -- :func:`style_suite`, a deterministic sample over labels and variations;
* :mod:`.recordings` -- :func:`recording`, minutes of everyday movement with labelled gestures;
* :mod:`.sensor` -- :func:`kinect_like`, a sampled movement as a Kinect v1 would see it (jitter, frame rate,
  lost frames, wobbling bones, a calibration pose before and after), and :func:`sensor_trajectory`, those
  frames through the keypoint reader's path.

This package imports only the model (rotation, timing, body, movement,
operations, kinematics; :func:`sensor_trajectory` also the keypoint reader,
when called); it knows nothing of the classifier or the store.
"""

from .bodies import BODY_NAMES, bodies, body_named
from .gestures import (GESTURES, HARD_NEGATIVES, HEIGHT_BANDS, HEIGHTS, LABELS, WAVE_JOINTS, Generated, draw_params,
                       generate)
from .recordings import Recording, TrueSpan, recording, recordings
from .sensor import CALIBRATION_POSES, KINECT_V1_SIGMA, SensorFrames, calibration_positions, kinect_like, sensor_trajectory
from .suite import Spec, build_spec, style_suite, suite_specs
from .timeline import Timeline

__all__ = ["BODY_NAMES", "bodies", "body_named", "GESTURES", "HARD_NEGATIVES", "HEIGHT_BANDS", "HEIGHTS", "LABELS",
           "WAVE_JOINTS", "Generated", "draw_params", "generate", "Timeline", "Recording", "TrueSpan", "recording",
           "recordings", "Spec", "build_spec", "style_suite", "suite_specs", "CALIBRATION_POSES", "KINECT_V1_SIGMA",
           "SensorFrames", "calibration_positions", "kinect_like", "sensor_trajectory"]
