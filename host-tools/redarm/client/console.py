"""The interactive terminal's screen side: colours and prefixes, and printing events that arrive
while the user is typing without wrecking the prompt (readline)."""
import os
import sys
import threading

try:
    import readline
except ImportError:  # not on every platform; the terminal then works without history
    readline = None

_COLOURS = {"ok": "32", "error": "31;1", "event": "36", "fault": "33;1", "data": "0", "note": "2",
            "sent": "2"}
PREFIX = {"ok": "", "error": "!! ", "event": "<< ", "fault": "<< ", "data": "   ", "note": "-- ", "sent": ">> "}


class Console:
    def __init__(self, stream=None, colour=None, interactive=None):
        self.out = stream or sys.stdout
        tty = hasattr(self.out, "isatty") and self.out.isatty()
        self.colour = tty and not os.environ.get("NO_COLOR") if colour is None else colour
        self.interactive = (tty and sys.stdin.isatty()) if interactive is None else interactive
        self.prompt = "redarm> "
        self.at_prompt = False
        self._lock = threading.Lock()

    def paint(self, kind, text):
        prefix = PREFIX.get(kind, "")
        if not self.colour:
            return prefix + text
        return f"\x1b[{_COLOURS.get(kind, '0')}m{prefix}{text}\x1b[0m"

    def show(self, kind, text):
        """Print one line; if the user is at the prompt, redraw it and what they typed below."""
        with self._lock:
            line = self.paint(kind, text)
            if self.at_prompt and self.interactive:
                buffer = readline.get_line_buffer() if readline else ""
                self.out.write(f"\r\x1b[K{line}\n{self.prompt}{buffer}")
            else:
                self.out.write(line + "\n")
            self.out.flush()


def setup_readline(history_path, words, console=None):
    """History in `history_path` and Tab completion of the table's command codes."""
    if readline is None:
        return lambda: None
    try:
        readline.read_history_file(history_path)
    except (FileNotFoundError, OSError):
        pass
    readline.set_history_length(2000)
    choices = sorted(words)

    def complete(text, state):
        matches = [w for w in choices if w.startswith(text.upper())]
        return matches[state] if state < len(matches) else None

    readline.set_completer(complete)
    if console is not None:  # the prompt is on screen only from here: events printed before go above it
        readline.set_pre_input_hook(lambda: setattr(console, "at_prompt", True))
    readline.set_completer_delims(" ")
    readline.parse_and_bind("tab: complete")

    def save():
        try:
            readline.write_history_file(history_path)
        except OSError:
            pass
    return save
