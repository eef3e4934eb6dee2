"""Tests of dicpp.tsp."""
