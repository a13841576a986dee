"""What crosses the boundary between the server and an agent (numpy only): percepts, actions, game
constants, play modes, the team sides and the s-expression text."""

from .actions import Action, Actions, legal_message
from .constants import Coefficients, Noise
from .field import Field
from .percepts import GameInfo, Heard, Percept, Percepts
from .playmodes import PLAY_MODES
from .sexp import ProtocolError
from .side import Side

__all__ = [
    "Action",
    "Actions",
    "Coefficients",
    "Field",
    "GameInfo",
    "Heard",
    "Noise",
    "PLAY_MODES",
    "Percept",
    "Percepts",
    "ProtocolError",
    "Side",
    "legal_message",
]
