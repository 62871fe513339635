"""A diffusers AttnProcessor that also records cross-attention probabilities, for the capture parity tests."""
from diffusers.models.attention_processor import AttnProcessor


class CaptureProcessor(AttnProcessor):
    """Records the head-averaged probabilities of cross-attention layers whose queries number `tokens`; with
    `conditional_half`, only the second half of a CFG batch of two."""

    def __init__(self, tokens, store, conditional_half=False):
        self.tokens = tokens
        self.store = store
        self.conditional_half = conditional_half

    def __call__(self, attn, hidden_states, encoder_hidden_states=None, attention_mask=None, temb=None, scale=1.0):
        if encoder_hidden_states is not None and hidden_states.shape[1] == self.tokens:
            query = attn.head_to_batch_dim(attn.to_q(hidden_states))
            key = attn.head_to_batch_dim(attn.to_k(encoder_hidden_states))
            probs = attn.get_attention_scores(query, key, None)
            batch = hidden_states.shape[0]
            maps = probs.reshape(batch, attn.heads, probs.shape[1], probs.shape[2]).mean(1)
            self.store.append(maps[batch // 2:] if self.conditional_half and batch == 2 else maps)
        return super().__call__(attn, hidden_states, encoder_hidden_states, attention_mask, temb, scale)
