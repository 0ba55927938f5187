"""The exceptions of pshield: every one carries a stable id (docs/errors.md)."""


class Error(Exception):
    """Bad input to pshield: ``.id`` (e.g. ``pshield.scenario.E012``), ``.file``,
    ``.pointer`` (a JSON pointer, may be empty), ``.line``, ``.column`` and
    ``.message``; ``str(e)`` is the line the CLI prints."""

    def __init__(self, id, message, file="", pointer="", line=0, column=0, text=None):
        self.id = id
        self.message = message
        self.file = file
        self.pointer = pointer
        self.line = line
        self.column = column
        super().__init__(text if text is not None else f"{id}: {message}")


class ScenarioError(Error):
    """A scenario, map or .scen file that is not valid (ids pshield.scenario.*,
    pshield.map.*, pshield.scen.*, pshield.io.*, pshield.json.*)."""


class CertificateError(Error):
    """A certificate that is malformed (pshield.cert.E001), or, from
    check_certificate(..., strict=True), one whose claims do not hold
    (pshield.python.E002; ``.problems`` lists them)."""

    def __init__(self, *args, problems=(), **kwargs):
        super().__init__(*args, **kwargs)
        self.problems = list(problems)


class PolicyError(Error):
    """A policy file that is malformed or for another scenario (pshield.policy.*)."""


class LimitError(Error):
    """A budget was hit (pshield.verify.E001): the input is fine, the search was cut short."""


class ArgumentError(Error, ValueError, TypeError):
    """A bad argument to a pshield function: wrong type, shape, range, unknown
    agent name (pshield.python.E001). Also a ValueError and a TypeError."""

    def __init__(self, message):
        super().__init__("pshield.python.E001", message)


def _from_native(id, file, pointer, line, column, message, text):
    area = id.split(".")[1] if id.count(".") >= 2 else ""
    cls = {
        "scenario": ScenarioError,
        "map": ScenarioError,
        "scen": ScenarioError,
        "io": ScenarioError,
        "json": ScenarioError,
        "cert": CertificateError,
        "policy": PolicyError,
        "verify": LimitError,
    }.get(area, Error)
    return cls(id, message, file=file, pointer=pointer, line=line, column=column, text=text)
