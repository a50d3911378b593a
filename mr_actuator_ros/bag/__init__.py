"""rosbag2-compatible MCAP bags (pure: nothing here imports rclpy).

- :mod:`.writer`  ``BagWriter`` (a rosbag2 Jazzy bag directory), ``ThreadedBagWriter``,
                  ``BagRecord`` (what they write, in the order every call takes it).
- :mod:`.reader`  ``BagReader`` (ours and other writers' bags, MCAP or sqlite3), ``bag_info``.
- :mod:`.repair`  ``repair_bag`` (rebuild summaries and metadata.yaml after a crash).
- :mod:`.msgdefs` ros2msg schema text and RIHS01 type hashes from ``share/<pkg>/msg``.
- :mod:`.qos`     QoS profiles as rosbag2 records them; rosbag2's QoS adaptation.
"""
from .reader import BagError, BagMessage, BagReader, TopicInfo, bag_info
from .repair import RepairReport, repair_bag
from .writer import BagRecord, BagWriter, ThreadedBagWriter

__all__ = ['BagError', 'BagMessage', 'BagReader', 'BagRecord', 'BagWriter', 'RepairReport',
           'ThreadedBagWriter', 'TopicInfo', 'bag_info', 'repair_bag']
