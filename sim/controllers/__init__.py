"""Voltage laws for the MR dampers, each runnable inside the compiled kernel."""

from .base import Controller, ControllerError
from .constant import ConstantVoltage, Passive
from .fuzzy import FuzzyController
from .pid import PIDHeaviside

__all__ = ["Controller", "ControllerError", "ConstantVoltage", "Passive", "FuzzyController", "PIDHeaviside"]
