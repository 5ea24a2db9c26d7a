#!/usr/bin/env bash
# Turns the fringe command's own help texts into a man page or a bash
# completion, so neither can drift from `fringe --help` and
# `fringe help <command>`:
#   help_to.sh man  FRINGE > fringe.1
#   help_to.sh bash FRINGE > fringe        (bash-completion/completions/fringe)
set -euo pipefail
what=${1:?man or bash}
fringe=${2:?the fringe binary}

top=$("$fringe" --help)
version=$("$fringe" --version | awk '{print $2}')
# The commands: the indented lines between "commands:" and the next blank line.
commands=$(printf '%s\n' "$top" | awk '/^commands:/{on=1; next} on && /^$/{exit} on {print $1}')

# Options of a command: every --name in its help text, once.
options() { "$fringe" help "$1" | grep -o -- '--[a-z][a-z0-9-]*' | sort -u | tr '\n' ' '; }

# troff: escape backslashes, and lines starting with . or '.
roff() { sed -e 's/\\/\\e/g' -e "s/^\\([.']\\)/\\\\\\&\\1/" -e 's/-/\\-/g'; }

case $what in
man)
	cat <<EOF
.TH FRINGE 1 "" "fringe $version" "User Commands"
.SH NAME
fringe \\- single-frame colour fringe 3D scanner
.SH SYNOPSIS
.B fringe
.I command
.RI [ options ]
.br
.B fringe help
.I command
.br
.B fringe \\-\\-version
.SH DESCRIPTION
A projector shows one De Bruijn colour-coded fringe pattern, a camera takes one frame,
and
.B fringe
turns that frame into heights and a point cloud. Every command takes
.BR \\-\\-json ,
.BR \\-q / \\-\\-quiet ,
.BR \\-v / \\-\\-verbose
and
.BR \\-h / \\-\\-help ;
.B \\-o
.I DIR
is
.B \\-\\-out
and
.B \\-j
.I N
is
.BR \\-\\-threads .
With
.BR \\-\\-json ,
a failure also prints {"ok": false, "error": ..., "exit": N} on standard output.
.SH COMMANDS
EOF
	printf '%s\n' "$top" | awk '/^commands:/{on=1; next} on && /^$/{exit} on' | while read -r name summary; do
		printf '.TP\n.B %s\n' "$name"
		printf '%s\n' "$summary" | roff
	done
	for c in $commands; do
		printf '.SS "fringe %s"\n.nf\n' "$c"
		"$fringe" help "$c" | roff
		printf '.fi\n'
	done
	cat <<'EOF'
.SH EXIT STATUS
.TP
0
success
.TP
2
bad command line or absurd parameter
.TP
3
a file or device that does not exist
.TP
4
a malformed, truncated or wrong-size file or frame
.TP
5
a frame with nothing to decode, or not of the calibration's pattern
.TP
6
a calibration file that fails its checks, or a calibration that fails
.TP
7
a device error (I/O, protocol, NACK, vanished)
.TP
8
a device wait that timed out
.TP
9
no permission for a file or device
.TP
10
an output that could not be written
.TP
70
an internal error (a bug)
.SH FILES
.TP
.I <prefix>/share/fringe/scenes/
the simulated head's scenes; a relative scene path that does not exist is looked up here
.TP
.I /etc/fringe/rpi.conf
the real head's configuration (\-\-board rpi)
EOF
	;;
bash)
	cat <<EOF
# bash completion for fringe $version (made by host/apps/fringe/help_to.sh from the help texts)
_fringe()
{
	local cur=\${COMP_WORDS[COMP_CWORD]} prev=\${COMP_WORDS[COMP_CWORD-1]} cmd=\${COMP_WORDS[1]} opts
	if [ "\$COMP_CWORD" -eq 1 ]; then
		COMPREPLY=(\$(compgen -W "$(printf '%s ' $commands)help version --help --version" -- "\$cur"))
		return
	fi
	if [ "\$cmd" = help ] && [ "\$COMP_CWORD" -eq 2 ]; then
		COMPREPLY=(\$(compgen -W "$(printf '%s ' $commands)" -- "\$cur"))
		return
	fi
	case \$cmd in
EOF
	for c in $commands; do
		printf '\t%s) opts="%s" ;;\n' "$c" "$(options "$c")"
	done
	cat <<'EOF'
	*) opts="" ;;
	esac
	if [[ $cur == -* ]]; then
		COMPREPLY=($(compgen -W "$opts --json --quiet --verbose --help" -- "$cur"))
	else
		COMPREPLY=($(compgen -f -- "$cur"))
		compopt -o filenames 2>/dev/null
	fi
}
complete -F _fringe fringe
EOF
	;;
*)
	echo "help_to.sh: man or bash, not $what" >&2
	exit 2
	;;
esac
