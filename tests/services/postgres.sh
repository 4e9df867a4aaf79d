#!/usr/bin/env bash
# Throwaway PostgreSQL server for tests.
#   postgres.sh start      -> installs Debian's postgresql if missing (apt-get, as root), starts a
#                             cluster in a new temp dir on a free localhost port, creates database
#                             "optim"; prints DIR=... PORT=... URL=...
#   postgres.sh stop DIR   -> stops that cluster and deletes DIR
# Exits non-zero with a one-line reason on stderr where a server cannot be started.
set -euo pipefail

find_bin() {
  local b
  b=$(command -v "$1" 2>/dev/null || true)
  [ -n "$b" ] || b=$(ls /usr/lib/postgresql/*/bin/"$1" 2>/dev/null | sort -V | tail -1 || true)
  echo "$b"
}

PATH="$PATH:/usr/sbin:/sbin"  # runuser lives there; a minimal PATH may lack it

as_pg() {  # run as the unprivileged server user when we are root
  if [ "$(id -u)" != 0 ]; then "$@"
  elif command -v runuser >/dev/null; then runuser -u postgres -- "$@"
  else su -s /bin/sh postgres -c "$(printf '%q ' "$@")"; fi
}

case "${1:-}" in
start)
  if [ -z "$(find_bin initdb)" ]; then
    if [ "$(id -u)" != 0 ]; then echo "initdb not found and not root (cannot apt-get install postgresql)" >&2; exit 3; fi
    command -v apt-get >/dev/null || { echo "initdb not found and no apt-get" >&2; exit 3; }
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq postgresql) >/dev/null 2>&1 \
      || { echo "apt-get install postgresql failed" >&2; exit 3; }
  fi
  INITDB=$(find_bin initdb); PG_CTL=$(find_bin pg_ctl); CREATEDB=$(find_bin createdb)
  [ -n "$INITDB" ] && [ -n "$PG_CTL" ] || { echo "initdb/pg_ctl not found after install" >&2; exit 3; }
  if [ "$(id -u)" = 0 ] && ! id postgres >/dev/null 2>&1; then echo "no 'postgres' user to run the server as" >&2; exit 3; fi
  DIR=$(mktemp -d "${TMPDIR:-/tmp}/pgtest.XXXXXX")
  chmod 755 "$DIR"
  [ "$(id -u)" = 0 ] && chown postgres "$DIR"
  PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  as_pg "$INITDB" -D "$DIR/data" -A trust -U postgres --no-sync >"$DIR/initdb.log" 2>&1 \
    || { echo "initdb failed: $(tail -1 "$DIR/initdb.log")" >&2; rm -rf "$DIR"; exit 3; }
  as_pg "$PG_CTL" -D "$DIR/data" -l "$DIR/server.log" -w -t 30 \
    -o "-p $PORT -k $DIR -c listen_addresses=127.0.0.1 -c fsync=off -c synchronous_commit=off" start >/dev/null \
    || { echo "pg_ctl start failed: $(tail -1 "$DIR/server.log")" >&2; rm -rf "$DIR"; exit 3; }
  as_pg "$CREATEDB" -h 127.0.0.1 -p "$PORT" -U postgres optim
  echo "DIR=$DIR PORT=$PORT URL=postgresql+psycopg2://postgres@127.0.0.1:$PORT/optim"
  ;;
stop)
  DIR=${2:?usage: postgres.sh stop DIR}
  PG_CTL=$(find_bin pg_ctl)
  [ -d "$DIR/data" ] && as_pg "$PG_CTL" -D "$DIR/data" -m immediate -w stop >/dev/null 2>&1 || true
  rm -rf "$DIR"
  ;;
*)
  echo "usage: $0 start | stop DIR" >&2; exit 2 ;;
esac
