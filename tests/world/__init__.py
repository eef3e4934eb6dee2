"""Tests of dicpp.world."""
