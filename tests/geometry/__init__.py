"""Tests of dicpp.geometry."""
