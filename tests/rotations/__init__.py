"""Tests of the reference package (rotations/)."""
