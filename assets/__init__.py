"""MJCF models and meshes, one folder per model (MuJoCo Menagerie layout). Data only."""

from pathlib import Path

ROOT = Path(__file__).resolve().parent
