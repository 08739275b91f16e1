"""The one error type: bad input named in one line, exit status 2."""

import difflib


class PlotError(Exception):
    """A problem with what the user gave (file, variable, axis, option)."""


def closest(word, names):
    """The closest of `names` to `word`, or None when nothing is close."""
    names = [str(n) for n in names]
    close = difflib.get_close_matches(word, names, n=1, cutoff=0.6)
    if close:
        return close[0]
    lower = {n.lower(): n for n in names}
    return lower.get(word.lower())


def listing(names, limit=14):
    """'a, b, c' (shortened past `limit`)."""
    names = [str(n) for n in names]
    if not names:
        return "none"
    if len(names) > limit:
        return ", ".join(names[:limit]) + ", ... (%d in all)" % len(names)
    return ", ".join(names)


def not_found(what, word, where, plural, names):
    """PlotError "variable 'powr' is not in fig3.h5 (variables: ...; did you
    mean 'power'?)"."""
    near = closest(word, names)
    hint = "; did you mean '%s'?" % near if near else ""
    return PlotError("%s '%s' is not %s (%s: %s%s)"
                     % (what, word, where, plural, listing(names), hint))
