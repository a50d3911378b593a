"""Test helpers for reading bags with an independent reader (rosbags), not the package's own."""
from rosbags.typesys import Stores, get_typestore

TS = get_typestore(Stores.ROS2_JAZZY)     # Jazzy's message definitions as rosbags ships them
