"""The survey web app (Starlette): the participant page, its JSON API and the images.

POST /api/participants        201 {"participant": token}; body {"invite": code} when the
                              survey takes invitations (403 without a known code, 409 for a
                              used one); 429 with Retry-After past the rate per address
GET  /api/next?participant=   200 {"pair", "target", "left": {"url"}, "right": {"url"},
                                   "done", "total"}, or 204 when every pair is voted
POST /api/votes               201 new, 409 repeated, 404 unknown participant or pair,
                              422 malformed body, 429 past the rate per address
GET  /api/results             the results object; needs "Authorization: Bearer <token>"
GET  /images/{key}            an image of the pairs file, by its opaque key only

Every body is capped while it streams in (413), every answer carries the security headers
of ``headers``, and with ``allowed_hosts`` any other Host header is answered 400.
"""

from __future__ import annotations

import secrets
from functools import lru_cache
from importlib import resources
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict
from starlette.applications import Starlette
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import FileResponse, HTMLResponse, JSONResponse, Response
from starlette.routing import Route
from starlette.types import ASGIApp

from idfra.config import SURVEY_BODY_TIMEOUT_S, SURVEY_MAX_BODY_BYTES, SURVEY_MAX_ID_CHARS
from idfra.survey.body import BadBody, PairId, Token, parse_body
from idfra.survey.bodycap import BodyCap
from idfra.survey.database import DuplicateVote, InviteRefused, SurveyDatabase
from idfra.survey.headers import SecurityHeaders, content_security_policy
from idfra.survey.limits import RateLimiter, client_address, retry_after
from idfra.survey.order import Showing, participant_order
from idfra.survey.pairs import PairSet
from idfra.survey.results import survey_results
from idfra.survey.settings import ServeSettings
from idfra.survey.writer import GroupWriter

ORDER_CACHE_SIZE = 4096  # participants whose order is kept computed
IMAGE_CACHE_SECONDS = 3600
INVITES_MARK = "{{invites}}"  # in the page: "required" or "off", read by its script


class VoteBody(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    participant: Token
    pair: PairId
    choice: Literal["left", "right"]


class JoinBody(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    invite: Token | None = None


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


def _page_html() -> str:
    return (
        resources.files("idfra.survey")
        .joinpath("templates", "survey.html")
        .read_text(encoding="utf-8")
    )


def _limited(limiter: RateLimiter, request: Request, proxy_headers: bool) -> Response | None:
    wait = limiter.take(client_address(request.scope, proxy_headers=proxy_headers))
    if wait <= 0:
        return None
    return JSONResponse(
        {"error": "too many requests from this address; try again later"},
        status_code=429,
        headers={"Retry-After": retry_after(wait)},
    )


def create_app(
    pairs: PairSet,
    db: SurveyDatabase,
    *,
    admin_token: str,
    settings: ServeSettings | None = None,
) -> ASGIApp:
    """The app serving ``pairs`` and recording votes in ``db``."""
    settings = settings or ServeSettings()
    db.register_pairs(pairs.pairs)
    writer = GroupWriter(db)
    total = len(pairs.pairs)
    page = _page_html().replace(INVITES_MARK, "required" if settings.invites else "off")
    joins = RateLimiter(settings.participants_per_minute)
    votes = RateLimiter(settings.votes_per_minute)

    @lru_cache(maxsize=ORDER_CACHE_SIZE)
    def order_of(seed: int) -> tuple[list[Showing], dict[str, Showing]]:
        order = participant_order(pairs.pairs, seed, swap=settings.swap)
        return order, {s.pair.id: s for s in order}

    async def index(request: Request) -> Response:
        return HTMLResponse(page, headers={"Cache-Control": "no-store"})

    async def health(request: Request) -> Response:
        return JSONResponse({"pairs": total})

    async def new_participant(request: Request) -> Response:
        refused = _limited(joins, request, settings.proxy_headers)
        if refused is not None:
            return refused
        raw = await request.body()
        try:
            body = (
                JoinBody()
                if not raw
                else parse_body(JoinBody, raw, request.headers.get("content-type"))
            )
        except BadBody as exc:
            return _error(422, str(exc))
        if settings.invites and body.invite is None:
            return _error(403, 'this survey is by invitation: the body needs {"invite": CODE}')
        job, token, _ = db.participant_job(body.invite if settings.invites else None)
        try:
            await writer.submit(job)
        except InviteRefused as exc:
            return _error(409 if exc.used else 403, str(exc))
        return JSONResponse({"participant": token}, status_code=201)

    async def next_pair(request: Request) -> Response:
        participant = request.query_params.get("participant")
        if not participant:
            return _error(422, "the query parameter 'participant' is required")
        if len(participant) > SURVEY_MAX_ID_CHARS:
            return _error(422, "the query parameter 'participant' is too long")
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
        refused = _limited(votes, request, settings.proxy_headers)
        if refused is not None:
            return refused
        raw = await request.body()
        try:
            body = parse_body(VoteBody, raw, request.headers.get("content-type"))
        except BadBody as exc:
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

    middleware = [
        Middleware(BodyCap, max_bytes=SURVEY_MAX_BODY_BYTES, timeout_s=SURVEY_BODY_TIMEOUT_S)
    ]
    if settings.allowed_hosts:
        middleware.insert(
            0, Middleware(TrustedHostMiddleware, allowed_hosts=list(settings.allowed_hosts))
        )
    app = Starlette(
        routes=[
            Route("/", index),
            Route("/healthz", health),
            Route("/api/participants", new_participant, methods=["POST"]),
            Route("/api/next", next_pair),
            Route("/api/votes", vote, methods=["POST"]),
            Route("/api/results", results),
            Route("/images/{key}", image),
        ],
        middleware=middleware,
        exception_handlers={404: not_found, 405: not_found},
        lifespan=writer.running,
    )
    return SecurityHeaders(app, csp=content_security_policy(page))
