"""The LLM layer: Chat Completions over any OpenAI-compatible server.

Public API:
    LLMClient(model=, base_url=, api_key=, run_dir=, ...)   one model on one server
        .ask_json(messages, Schema, stage=, temperature=, sample_key=) -> (Schema, CallRecord)
        .ask_text(messages, stage=, temperature=, sample_key=) -> (str, CallRecord)
        .usage -> Usage (snapshot; subtract two for a span)
    system_message, user_message(text, images, detail=), assistant_message, image_part
    Usage, CallRecord                        what calls cost
    PriceTable, Price                        USD per 1M tokens, overridable
    InvalidAnswerError (an LLMAnswerError)   no valid answer after the re-asks; has .record
    extract_json, json_candidates            tolerant JSON reading
    read_transcript(run_dir)                 the run's llm/calls.jsonl lines
"""

from idfra.config import ImageDetail
from idfra.llm.cache import CachedAnswer, ResponseCache, cache_key
from idfra.llm.client import (
    AnswerRejected,
    InvalidAnswerError,
    LLMClient,
    describe_validation_error,
    parse_answer,
    retry_after_seconds,
)
from idfra.llm.jsonparse import JSONExtractError, extract_json, json_candidates, loads_tolerant
from idfra.llm.messages import (
    ImageInput,
    Message,
    assistant_message,
    encode_image,
    image_part,
    system_message,
    text_part,
    user_message,
)
from idfra.llm.pricing import Price, PriceTable
from idfra.llm.transcript import Transcript, TranscriptEntry, read_transcript
from idfra.llm.usage import CallRecord, ResponseFormatKind, Usage

__all__ = [
    "AnswerRejected",
    "CachedAnswer",
    "CallRecord",
    "ImageDetail",
    "ImageInput",
    "InvalidAnswerError",
    "JSONExtractError",
    "LLMClient",
    "Message",
    "Price",
    "PriceTable",
    "ResponseCache",
    "ResponseFormatKind",
    "Transcript",
    "TranscriptEntry",
    "Usage",
    "assistant_message",
    "cache_key",
    "describe_validation_error",
    "encode_image",
    "extract_json",
    "image_part",
    "json_candidates",
    "loads_tolerant",
    "parse_answer",
    "read_transcript",
    "retry_after_seconds",
    "system_message",
    "text_part",
    "user_message",
]
