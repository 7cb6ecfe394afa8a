"""Demonstrations: recording, the scripted tester, loading and saving."""

from carrt.demos.base import Demonstration

__all__ = ["Demonstration"]
