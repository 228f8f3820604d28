"""From costed candidates to explanations: the explainer, its results, ranking and sentences,
and the explainers built on it (joint, uncertain, streaming)."""
