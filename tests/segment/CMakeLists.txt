# tests for segment
