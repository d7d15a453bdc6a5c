# bash completion of dexmon and dexmond, installed as completions/dexmon and completions/dexmond.
# The words come from the programs' own --help (never a copy of their lists): dexmon's commands,
# a command's options and its own words (alarms list|history|report), dexmond's options; file
# names elsewhere.

# The options (--name) in `PROG ARGS --help`.
_dexmon_options() { "$@" --help 2>/dev/null | grep -oE -- '--[a-z][a-z0-9-]*' | sort -u; }
# The lower-case words that open a line of `PROG ARGS --help` ("  eval   evaluate the ...").
_dexmon_words() { "$@" --help 2>/dev/null | sed -nE 's/^  ([a-z][a-z0-9_]*)( .*)?$/\1/p'; }

_dexmon()
{
    local cur=${COMP_WORDS[COMP_CWORD]} prog=${COMP_WORDS[0]} words=
    if [[ $cur == -* ]]; then
        if [[ $prog == *dexmond || COMP_CWORD -eq 1 ]]; then
            words=$(_dexmon_options "$prog")
        else
            words=$(_dexmon_options "$prog" "${COMP_WORDS[1]}")
        fi
    elif [[ $prog != *dexmond ]] && ((COMP_CWORD == 1)); then
        words=$(_dexmon_words "$prog")
    elif [[ $prog != *dexmond ]] && ((COMP_CWORD == 2)); then
        words=$(_dexmon_words "$prog" "${COMP_WORDS[1]}")
    fi
    if [[ -n $words ]]; then
        mapfile -t COMPREPLY < <(compgen -W "$words" -- "$cur")
    else
        mapfile -t COMPREPLY < <(compgen -f -- "$cur")
    fi
}

complete -o filenames -F _dexmon dexmon dexmond
