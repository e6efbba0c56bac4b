"""Voltage laws for the MR dampers, each runnable inside the compiled kernel."""

from .base import Controller, ControllerError
from .constant import ConstantVoltage, Passive, PassiveOn
from .fuzzy import FuzzyController
from .pid import PIDHeaviside
from .semi_active import Groundhook, Hybrid, LQRClipped, SkyhookContinuous, SkyhookOnOff, design_lqr

__all__ = ["Controller", "ControllerError", "ConstantVoltage", "Passive", "PassiveOn", "FuzzyController",
           "PIDHeaviside", "SkyhookOnOff", "SkyhookContinuous", "Groundhook", "Hybrid", "LQRClipped", "design_lqr"]
