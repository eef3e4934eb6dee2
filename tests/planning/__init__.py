"""Tests of dicpp.planning."""
