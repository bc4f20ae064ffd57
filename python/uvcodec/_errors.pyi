import enum

class Code(enum.IntEnum):
    OK = 0
    ARGUMENT = 1
    INPUT = 2
    BUFFER_TOO_SMALL = 3
    NOT_UVC = 4
    TRUNCATED = 5
    CORRUPT = 6
    VERSION = 7
    UNSUPPORTED = 8
    BOUND = 9
    MEMORY = 10
    LIMIT = 11

class Error(ValueError):
    code: Code
    message: str
    def __init__(self, code: int, message: str) -> None: ...

def argument_error(message: str) -> Error: ...
