#!/usr/bin/env python3
"""Checks that a result folder holds one complete set: its summary.json
manifest (written last) lists exactly the files in the folder, each with the
size and CRC-32 it names. Prints the manifest's frame name; exits 1 naming
the problem. Used by tests/e2e/kill_at_every_write.sh.

    check_set.py DIR"""
import json, os, sys, zlib

d = sys.argv[1]
def bad(m):
    print('check_set: %s: %s' % (d, m))
    sys.exit(1)
if not os.path.isdir(d):
    bad('no folder')
try:
    # One directory handle for the whole check: a folder replaced meanwhile
    # (stream --latest) is read as the set it was when opened.
    fd = os.open(d, os.O_RDONLY | os.O_DIRECTORY)
    m = json.loads(open(os.open('summary.json', os.O_RDONLY, dir_fd=fd), 'rb').read())
except (OSError, ValueError) as e:
    bad('no readable summary.json (%s)' % e)
if m.get('format') != 'fringe-result':
    bad('summary.json is not a fringe result manifest')
listed = {f['name']: f for f in m['files']}
present = set(os.listdir(fd)) - {'summary.json'}
if present < set(listed):
    bad('No such file: %s (the set is being removed)' % sorted(set(listed) - present))
if present != set(listed):
    bad('files %s, manifest lists %s' % (sorted(present), sorted(listed)))
for n, f in listed.items():
    try:
        b = open(os.open(n, os.O_RDONLY, dir_fd=fd), 'rb').read()
    except OSError as e:
        bad('%s: %s' % (n, e))
    if len(b) != f['bytes'] or '%08x' % (zlib.crc32(b) & 0xffffffff) != f['crc32']:
        bad('%s: %d bytes crc %08x, manifest says %d bytes crc %s' % (n, len(b), zlib.crc32(b) & 0xffffffff,
                                                                     f['bytes'], f['crc32']))
print(m['frame'])
