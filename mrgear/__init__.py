"""mrgear: a symbolic-to-numeric model generator and simulator for semi-active landing gear.

The import name is ``mrgear``; its subpackages live in the checkout's top-level
folders (``derive/``, ``generated/``, ``sim/``, ``analysis/``) and are mapped to
``mrgear.derive``, ``mrgear.generated``, ``mrgear.sim`` and ``mrgear.analysis`` by
setuptools' ``package-dir`` (see ``pyproject.toml``), for editable and wheel
installs alike.  Data flows one way: derive -> generated -> sim -> analysis.
"""

__version__ = "0.1.0"
