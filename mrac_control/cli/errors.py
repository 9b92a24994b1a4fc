"""The command line's errors in its own words: flags, not keywords.

The library's messages start with the name of the Python argument at
fault (``sample_time: ...``); on the command line that argument is a
flag (``--sample-time``). `flag_message` rewrites a message once, in
`mrac_control.cli.main`, from the subcommand's own flags (`flags_of`):

- the leading name, every Python name with an underscore in the text
  (``raise sample_time``) and a plain name where it is set or advised
  (``horizon = 30 s``, ``shorten horizon``) become the flag that sets
  it;
- a name the library uses for a flag's value under another name
  (`ALIASES`: ``timepts[-1]`` is the horizon) becomes that flag;
- a name no flag sets is said in words (`WORDS`: the scenario's
  ``output_spacing``), and advice to pass an option the command line
  does not have (``time_limit``) is dropped.
"""

import re

__all__ = ["ALIASES", "WORDS", "flags_of", "flag_message"]

#: Names in the library's messages for the value of a flag of another
#: name (the flag's ``dest``).
ALIASES = {"the horizon timepts[-1]": "horizon", "timepts[-1]": "horizon",
           "timepts": "horizon"}
#: Names no flag sets: their words on the command line (None: the
#: phrase that names them is dropped).
WORDS = {"output_spacing": "the scenario's output step",
         ", or pass a larger time_limit": None,
         " (time_limit = ": None}

_NAME = re.compile(r"^([A-Za-z_][\w.\[\]-]*(?:, [A-Za-z_][\w.\[\]-]*)*): ")


def flags_of(parser):
    """Return {dest: '--flag'} of a subcommand's parser's options."""
    return {action.dest: max(action.option_strings, key=len)
            for action in parser._actions     # argparse has no public list
            if any(s.startswith("--") for s in action.option_strings)
            and action.dest != "help"}


def _word(name, flags):
    dest = ALIASES.get(name, name)
    return flags.get(dest)


def flag_message(message, flags):
    """Return a library message with the command line's flags in it.

    Parameters
    ----------
    message : str
        The text of a `ValueError` or `TypeError`.
    flags : dict
        ``{dest: '--flag'}`` of the subcommand (`flags_of`).

    Returns
    -------
    str
        One line: the message with the argument names the subcommand's
        flags set replaced by the flags.
    """
    text = " ".join(str(message).split("\n"))
    head = _NAME.match(text)
    if head:
        names = [_word(n, flags) or n for n in head.group(1).split(", ")]
        text = ", ".join(names) + ": " + text[head.end():]
    for name, dest in ALIASES.items():
        if dest in flags:
            text = text.replace(name, flags[dest])
    for name, words in WORDS.items():
        if words is not None:
            text = re.sub(rf"(?<![\w-]){re.escape(name)}\b", words, text)
        elif name.startswith(" ("):          # "(time_limit = 600 s)"
            text = re.sub(re.escape(name) + r"[^)]*\)", "", text)
        else:
            text = text.replace(name, "")
    for dest, flag in flags.items():
        name = re.escape(dest)
        if "_" in dest:               # a Python name anywhere in the text
            # not in code: Robot(max_speed=...), f(x), x[0], 'name'
            text = re.sub(rf"(?<![\w.\-'(]){name}\b(?![(\['=])", flag,
                          text)
        else:                         # a plain word only where it is set
            text = re.sub(rf"(?<![\w-]){name} = ", f"{flag} = ", text)
            text = re.sub(rf"\b(shorten|raise|lower|lengthen) {name}\b",
                          rf"\1 {flag}", text)
    return text
