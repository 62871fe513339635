"""Makes diffusers 0.21's attention deterministic on Debian's torch 1.13.

Attention.get_attention_scores computes baddbmm(torch.empty(...), q, kᵀ, beta=0): PyTorch documents that beta=0
ignores the input, but this torch build's CPU baddbmm multiplies the uninitialised memory by 0, so a NaN left in
it leaks into the scores now and then (seen as NaN reference outputs in about one run in three). Passing an
all-zero additive mask makes diffusers take its beta=1 path instead: the same scores, without the garbage.
Importing this module installs the guard.
"""
import torch
from diffusers.models import attention_processor

_get_attention_scores = attention_processor.Attention.get_attention_scores


def _get_attention_scores_without_garbage(self, query, key, attention_mask=None):
    if attention_mask is None:
        attention_mask = torch.zeros(query.shape[0], query.shape[1], key.shape[1], dtype=query.dtype,
                                     device=query.device)
    return _get_attention_scores(self, query, key, attention_mask)


attention_processor.Attention.get_attention_scores = _get_attention_scores_without_garbage
