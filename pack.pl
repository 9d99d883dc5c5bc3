% SWI-Prolog pack description of placekb: library(placekb) is prolog/placekb.pl, its
% foreign library placekb4pl.so is built by CMake (CMakeLists.txt at the root).
%
% Install from a checkout (builds with CMake, then copies the .so to lib/<arch>/):
%     ?- pack_install('/path/to/placekb').
% Or use a build tree without installing:
%     swipl -p library=/path/to/placekb/prolog -p foreign=/path/to/placekb/build/lib
% or attach the checkout as a pack after copying build/lib/placekb4pl.so to
% lib/$(swipl --dump-runtime-variables | sed -n 's/PLARCH="\(.*\)";/\1/p')/:
%     ?- attach_packs('/path/to/parent-of-placekb', []).
name(placekb).
version('0.1.0').
title('Embedded knowledge store for VR demonstrations: KnowRob-style queries, placement models, costmaps').
keywords([knowrob, robcog, cram, placement, gmm, costmap, sqlite]).
author('placekb developers', 'placekb@localhost').
maintainer('placekb developers', 'placekb@localhost').
packager('placekb developers', 'placekb@localhost').
pack_version(2).
