"""Experiment recording: the scripts that produced the model card's tables (data experiment,
attempts, blends, ladder, stability, error decomposition, the card itself). They drive the
pipeline in `training/` (data -> models/encoding -> train -> export -> report) and share one
reporting helper, `reporting.py`; none imports another's internals.

    python3 -m training.experiments.NAME ...      bash training/experiments/NAME.sh ...
"""
