"""Agents of the IDfRA loop: Designer, Judge, Replanner, Selector (LLM and offline)."""
