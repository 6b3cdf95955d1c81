"""Batches: many targets of one config solved in worker processes (local or Ray), journaled and reported."""
