"""The error a user's mistake raises: the command line prints its one line and exits with code 2."""


class UserError(Exception):
    """Bad input (a missing file, a malformed YAML, unknown names): a one-line message for the user."""

    exit_code = 2

    def __init__(self, message: str):
        # Keep it to one line: Drake's and YAML's messages often span several.
        super().__init__(" ".join(str(message).split()))
