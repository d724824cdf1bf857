#!/usr/bin/env python3
"""Submits a manifest to OpenCue with PyOutline: one layer of N frames, frame k bakes shard
k-1 of the manifest (OpenCue frames count from 1, texgraph's shards from 0).

    python3 samples/batch/opencue_submit.py samples/batch/variants.json 8

Needs the opencue-pyoutline package and a Cuebot (CUEBOT_HOSTS); the render nodes need
texgraph on their PATH and the manifest, graphs and output folder at the same paths.
"""
import getpass
import os
import sys

import outline
import outline.cuerun
import outline.modules.shell

manifest = os.path.abspath(sys.argv[1])
shards = int(sys.argv[2]) if len(sys.argv) > 2 else 8

job = outline.Outline("texgraph-variants", shot="textures", show="testing", user=getpass.getuser())
# #IFRAME# is replaced by the frame number on the render node.
bake = outline.modules.shell.Shell(
    "bake",
    command=["/bin/sh", "-c",
             "texgraph batch '%s' --shard $((#IFRAME# - 1))/%d --quiet "
             "--report '%s.report.#IFRAME#.json'" % (manifest, shards, manifest)],
    range="1-%d" % shards,
    chunk=1)
job.add_layer(bake)
outline.cuerun.launch(job, use_pycuerun=False)
