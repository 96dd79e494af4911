"""Scenario YAML files shipped with the package. Data only."""

from pathlib import Path

ROOT = Path(__file__).resolve().parent
