"""mrgear: a symbolic-to-numeric model generator and simulator for semi-active landing gear.

The import name is ``mrgear``; its subpackages live in the checkout's top-level
folders (``derive/``, ``generated/``, ``sim/``, ``analysis/``) and are mapped to
``mrgear.derive``, ``mrgear.generated``, ``mrgear.sim`` and ``mrgear.analysis`` by
setuptools' ``package-dir`` (see ``pyproject.toml``), for editable and wheel
installs alike.  Data flows one way: derive -> generated -> sim -> analysis.

The Python front door is :mod:`mrgear.api`, re-exported here::

    import mrgear
    model = mrgear.load_model("aircraft10")
    run = model.simulate("bump", "fuzzy")

Importing mrgear changes nothing in the process (no numba cache location, no
matplotlib backend); :func:`configure` sets them when you want to.
"""

__version__ = "0.1.0"

import logging as _logging  # noqa: E402

# mrgear's modules log to "mrgear.<module>"; a program that configures logging sees them, others see nothing
_logging.getLogger(__name__).addHandler(_logging.NullHandler())

from mrgear.api import (FrequencyResponse, HysteresisLoops, Model, Modes, MrgearError, Tuning,  # noqa: E402
                        configure, derive_check, load_model, report, reproduce, validate)

# ``mrgear.derive`` is the derivation subpackage, callable as mrgear.api.derive (see derive/__init__.py):
# bound here so that it is the same object before and after any import of mrgear.derive.<module>.
import mrgear.derive as derive  # noqa: E402

__all__ = ["MrgearError", "Model", "load_model", "derive", "derive_check", "configure", "Modes", "FrequencyResponse",
           "HysteresisLoops", "Tuning", "validate", "report", "reproduce"]
