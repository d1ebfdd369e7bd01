"""Whether a request needs more than its best object: the model's calibrated list odds.

After "The robot should bring the tooth paste", a model that expects several things goes on
with " and" rather than ending with "."; the log-odds of the two is the list odds. Some names
are followed by "and" whatever is asked ("treatments and ..."), so the odds are contrasted
with the same answer's odds after the neutral requests of the relevance baselines (the
continuations " tooth paste and" and " tooth paste." are calibrated beside the forms: shipped
for the embedded model, else once per model). One scoring call a request, of two
continuations.
"""

from __future__ import annotations

from onsite.language import ChatModel
from onsite.planning.decompose.relevance import LIST_PHRASING, neutral_prompts, qa_prompt
from onsite.planning.decompose.words import list_continuations, spoken


def list_odds(instruction: str, label: str, model: ChatModel) -> float:
    """How much more than after a neutral request the model would go on listing after
    ``label``: the log-odds of " and" against "." for this request, less their neutral mean."""
    question, answer = LIST_PHRASING
    options = list_continuations(spoken(label))
    more, end = model.score(qa_prompt(question, answer, instruction), options)
    (more_mean, _), (end_mean, _) = model.score_spread(neutral_prompts(LIST_PHRASING), options)
    return (more - end) - (more_mean - end_mean)
