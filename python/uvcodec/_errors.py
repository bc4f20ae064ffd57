"""uvcodec.Error and uvcodec.Code: the library's failures as Python exceptions."""
import enum

from . import _core

Code = enum.IntEnum("Code", _core.CODES)
Code.__doc__ = "libuvc's result codes: uvc.h's uvc_code, UVC_ERROR_ dropped (Error.code is one)."


class Error(ValueError):
    """A call failed: the library's code (:class:`Code`) and its message.

    The message names the field, window or vector at fault, as the ``uvc`` command line prints it.
    ``str(error)`` is the message followed by the code's name, e.g.
    ``"... (truncated)"``. Bad arguments found before the library is called (an array that is not
    (N, 3), an unknown quantizer) carry ``Code.ARGUMENT``.
    """

    def __init__(self, code: int, message: str) -> None:
        super().__init__(code, message)
        self.code = Code(code)
        self.message = message

    def __str__(self) -> str:
        return f"{self.message} ({_core.code_string(int(self.code))})"


def argument_error(message: str) -> Error:
    """An :class:`Error` for a bad argument, found before the library is called."""
    return Error(Code.ARGUMENT, message)
