"""The real devices: an Intel RealSense D435 through pyrealsense2 and a Vstone Sota over TCP.

``RealSenseCamera`` (``ucql.hardware.realsense``) and ``SotaClient``
(``ucql.hardware.sota_client``) implement the same ``ucql.devices`` Camera and Robot protocols
as the simulator, so the runtime cannot tell them apart. pyrealsense2 is an optional extra: it
is imported only when a camera is opened or a recording written, so the robot client works
without it. The robot protocol is in ``ucql.hardware.protocol`` (docs/sota_protocol.md).
"""

from ucql.hardware.realsense import RealSenseCamera
from ucql.hardware.sota_client import SotaClient

__all__ = ["RealSenseCamera", "SotaClient"]
