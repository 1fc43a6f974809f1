"""The paper's human pairwise survey: a web app that shows each participant every pair of
designs (IDfRA against Blox-Net, for the same target) and records one vote per pair in
SQLite; results with 95 % Wilson intervals, and the raw votes as CSV."""

from idfra.survey.database import SCHEMA_VERSION, SurveyDatabase, open_existing
from idfra.survey.pairs import PairSet, load_pairs
from idfra.survey.results import plot_results, survey_results, votes_csv, wilson_interval
from idfra.survey.server import SurveyServer, serve

__all__ = [
    "SCHEMA_VERSION",
    "PairSet",
    "SurveyDatabase",
    "SurveyServer",
    "load_pairs",
    "open_existing",
    "plot_results",
    "serve",
    "survey_results",
    "votes_csv",
    "wilson_interval",
]
