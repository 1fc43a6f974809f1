"""How a survey is served: who may join, how fast, and behind what."""

from __future__ import annotations

from dataclasses import dataclass

from idfra.config import SURVEY_PARTICIPANTS_PER_MINUTE, SURVEY_VOTES_PER_MINUTE


@dataclass(frozen=True)
class ServeSettings:
    swap: bool = True  # mirror each pair by the participant's seeded coin
    invites: bool = False  # joining needs a single-use invitation code
    participants_per_minute: int = SURVEY_PARTICIPANTS_PER_MINUTE  # per client address
    votes_per_minute: int = SURVEY_VOTES_PER_MINUTE  # per client address
    proxy_headers: bool = False  # the client address is the last X-Forwarded-For entry
    allowed_hosts: tuple[str, ...] = ()  # Host headers answered; empty: any
    allow_identical: bool = False  # serve pairs whose two images are the same bytes
