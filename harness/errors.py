"""The one base class of user mistakes: each carries one sentence naming the problem."""


class UserError(ValueError):
    """A request that cannot be carried out as given (bad file, bad value, unknown name)."""
