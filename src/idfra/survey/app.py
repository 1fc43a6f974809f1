"""The survey web app (Starlette): the participant page, its JSON API and the images.

POST /api/participants        201 {"participant": token}
GET  /api/next?participant=   200 {"pair", "target", "left": {"url"}, "right": {"url"},
                                   "done", "total"}, or 204 when every pair is voted
POST /api/votes               201 new, 409 repeated, 404 unknown participant or pair,
                              422 malformed body
GET  /api/results             the results object; needs "Authorization: Bearer <token>"
GET  /images/{key}            an image of the pairs file, by its opaque key only
"""

from __future__ import annotations

import json
import secrets
from functools import lru_cache
from importlib import resources
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError
from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import FileResponse, HTMLResponse, JSONResponse, Response
from starlette.routing import Route

from idfra.survey.database import DuplicateVote, SurveyDatabase
from idfra.survey.order import Showing, participant_order
from idfra.survey.pairs import PairSet
from idfra.survey.results import survey_results
from idfra.survey.writer import GroupWriter

MAX_BODY_BYTES = 4096  # a vote is a few dozen bytes
ORDER_CACHE_SIZE = 4096  # participants whose order is kept computed
IMAGE_CACHE_SECONDS = 3600


class VoteBody(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    participant: str
    pair: str
    choice: str

    def check(self) -> None:
        if self.choice not in ("left", "right"):
            raise ValueError("choice must be 'left' or 'right'")


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


def _page_html() -> str:
    return (
        resources.files("idfra.survey")
        .joinpath("templates", "survey.html")
        .read_text(encoding="utf-8")
    )


def create_app(
    pairs: PairSet, db: SurveyDatabase, *, admin_token: str, swap: bool = True
) -> Starlette:
    """The app serving ``pairs`` and recording votes in ``db``."""
    db.register_pairs(pairs.pairs)
    writer = GroupWriter(db)
    total = len(pairs.pairs)
    page = _page_html()

    @lru_cache(maxsize=ORDER_CACHE_SIZE)
    def order_of(seed: int) -> tuple[list[Showing], dict[str, Showing]]:
        order = participant_order(pairs.pairs, seed, swap=swap)
        return order, {s.pair.id: s for s in order}

    async def index(request: Request) -> Response:
        return HTMLResponse(page, headers={"Cache-Control": "no-store"})

    async def health(request: Request) -> Response:
        return JSONResponse({"pairs": total})

    async def new_participant(request: Request) -> Response:
        job, token, _ = db.participant_job()
        await writer.submit(job)
        return JSONResponse({"participant": token}, status_code=201)

    async def next_pair(request: Request) -> Response:
        participant = request.query_params.get("participant")
        if not participant:
            return _error(422, "the query parameter 'participant' is required")
        seed = db.participant_seed(participant)
        if seed is None:
            return _error(404, "unknown participant")
        voted = db.voted_pairs(participant)
        order, _ = order_of(seed)
        upcoming = next((s for s in order if s.pair.id not in voted), None)
        if upcoming is None:
            return Response(status_code=204)
        return JSONResponse(
            {
                "pair": upcoming.pair.id,
                "target": upcoming.pair.target,
                "left": {"url": f"/images/{upcoming.left_key}"},
                "right": {"url": f"/images/{upcoming.right_key}"},
                "done": sum(1 for s in order if s.pair.id in voted),
                "total": total,
            }
        )

    async def vote(request: Request) -> Response:
        raw = await request.body()
        if len(raw) > MAX_BODY_BYTES:
            return _error(422, f"the body is larger than {MAX_BODY_BYTES} bytes")
        try:
            body = VoteBody.model_validate(json.loads(raw))
            body.check()
        except (json.JSONDecodeError, UnicodeDecodeError):
            return _error(422, "the body is not JSON")
        except ValidationError as exc:
            first = exc.errors()[0]
            where = ".".join(str(p) for p in first["loc"]) or "body"
            return _error(422, f"{where}: {first['msg']}")
        except ValueError as exc:
            return _error(422, str(exc))
        seed = db.participant_seed(body.participant)
        if seed is None:
            return _error(404, "unknown participant")
        showing = order_of(seed)[1].get(body.pair)
        if showing is None:
            return _error(404, "unknown pair")
        try:
            vote_id = await writer.submit(
                db.vote_job(
                    body.participant,
                    body.pair,
                    body.choice,
                    showing.swapped,
                    showing.method_of(body.choice),
                )
            )
        except DuplicateVote:
            return _error(409, "this participant has already voted on this pair")
        return JSONResponse({"vote": vote_id}, status_code=201)

    async def results(request: Request) -> Response:
        header = request.headers.get("authorization", "")
        scheme, _, token = header.partition(" ")
        if scheme.lower() != "bearer" or not secrets.compare_digest(
            token.strip().encode(), admin_token.encode()
        ):
            return JSONResponse(
                {"error": "needs Authorization: Bearer <admin token>"},
                status_code=401,
                headers={"WWW-Authenticate": "Bearer"},
            )
        return JSONResponse(survey_results(db))

    async def image(request: Request) -> Response:
        found = pairs.images.get(request.path_params["key"])
        if found is None:
            return _error(404, "no such image")
        return FileResponse(
            found.path,
            media_type=found.media_type,
            headers={"Cache-Control": f"private, max-age={IMAGE_CACHE_SECONDS}"},
        )

    async def not_found(request: Request, exc: Any) -> Response:
        return _error(getattr(exc, "status_code", 404), getattr(exc, "detail", "not found"))

    return Starlette(
        routes=[
            Route("/", index),
            Route("/healthz", health),
            Route("/api/participants", new_participant, methods=["POST"]),
            Route("/api/next", next_pair),
            Route("/api/votes", vote, methods=["POST"]),
            Route("/api/results", results),
            Route("/images/{key}", image),
        ],
        exception_handlers={404: not_found, 405: not_found},
        lifespan=writer.running,
    )
