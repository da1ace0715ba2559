"""pegsn: pursuit-evasion games with sensor networks.

The layers follow the paper's Fig. 3, bottom-up: ``network`` (sensing, fusion,
transport), ``dynamics`` (pursuers and evaders), ``tracking``, ``control``,
``assignment``, ``planning``, ``following``, tied together by ``sim``.
"""

from pegsn.registry import register

__version__ = "0.1.0"

__all__ = ["register"]
