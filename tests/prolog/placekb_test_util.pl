% Helpers for the plunit tests of library(placekb). Not a test file itself (ctest runs
% only tests/prolog/*_test.pl).
:- module(placekb_test_util,
          [ shared_file_or_skip/2,      % +Relative, -Path
            temp_store/1,               % -DbFile
            temp_dir/1,                 % -Dir
            write_synthetic_episode/4,  % +Dir, +Name, +NEvents, +NSamples
            synthetic_bowl_grasps/3,    % +Name, +NEvents, -Sorted [Ev-Start-End]
            synthetic_pose/2,           % +K, -Pose of sample K of Obj_1
            open_synthetic_store/4,     % -Db, +Name, +NEvents, +NSamples
            remove_store/1,             % +Db
            placekb_cli/1               % +Args: runs the built placekb CLI, fails on non-zero exit
          ]).
:- use_module(library(placekb)).
:- use_module(library(filesex)).
:- use_module(library(lists)).
:- use_module(library(process)).
:- use_module(library(readutil)).

%!  shared_file_or_skip(+Relative, -Path) is det.
%
%   Path of ../shared/data/Relative ($PLACEKB_SHARED_DATA); halts with 77 (ctest SKIP)
%   after a visible SKIPPED line when it is absent.
shared_file_or_skip(Relative, Path) :-
    (   getenv('PLACEKB_SHARED_DATA', Dir)
    ->  true
    ;   Dir = '../shared/data'
    ),
    directory_file_path(Dir, Relative, Path),
    (   exists_file(Path)
    ->  true
    ;   format(user_error, "SKIPPED: ~w is absent (tests that need ../shared/data do not run)~n",
               [Path]),
        halt(77)
    ).

temp_store(Db) :-
    tmp_file(placekb, Base),
    atom_concat(Base, '.db', Db).

temp_dir(Dir) :-
    tmp_file(placekb_ep, Dir),
    make_directory(Dir).

%!  write_synthetic_episode(+Dir, +Name, +NEvents, +NSamples) is det.
%
%   Writes EventData_Name.json and RawData_Name.json (SPEC §1.1, §1.3) whose content
%   is known by construction:
%     - entities Obj_I (I in 1..NEvents; class Bowl for even I, Cup for odd I),
%       Table_1 (surface), RightHand_1, LeftHand_1 (hands);
%     - GraspingSomething_I from I to I+0.5 on Obj_I, by RightHand_1 (odd I) or
%       LeftHand_1 (even I); TouchingSituation_I from I-0.5 to I, inContact Obj_I, Table_1;
%     - NSamples pose samples of Obj_1, sample K at t = K/10 with pose synthetic_pose/2.
write_synthetic_episode(Dir, Name, NEvents, NSamples) :-
    format(atom(EvFile), "~w/EventData_~w.json", [Dir, Name]),
    setup_call_cleanup(open(EvFile, write, Out),
                       write_events(Out, Name, NEvents),
                       close(Out)),
    format(atom(RawFile), "~w/RawData_~w.json", [Dir, Name]),
    setup_call_cleanup(open(RawFile, write, Raw),
                       forall(between(0, NSamples, K0),
                              ( K0 < NSamples -> write_sample(Raw, K0) ; true )),
                       close(Raw)).

write_events(Out, Name, N) :-
    End is N + 1,
    format(Out, '{"format": "robcog-events/1", "episode": "~w", "start": 0.0, "end": ~w,~n', [Name, End]),
    format(Out, ' "entities": [~n', []),
    forall(between(1, N, I),
           ( class_of(I, C), format(Out, '  {"id": "Obj_~w", "class": "~w"},~n', [I, C]) )),
    format(Out, '  {"id": "Table_1", "class": "IslandArea", "kind": "surface"},~n', []),
    format(Out, '  {"id": "RightHand_1", "class": "RightHand", "kind": "hand"},~n', []),
    format(Out, '  {"id": "LeftHand_1", "class": "LeftHand", "kind": "hand"}],~n', []),
    format(Out, ' "events": [~n', []),
    forall(between(1, N, I),
           ( S is float(I), E is I + 0.5, T0 is I - 0.5,
             ( I mod 2 =:= 1 -> H = 'RightHand_1' ; H = 'LeftHand_1' ),
             format(Out, '  {"id": "GraspingSomething_~w", "type": "GraspingSomething", "start": ~w, "end": ~w, "objectActedOn": "Obj_~w", "performedBy": "~w"},~n',
                    [I, S, E, I, H]),
             ( I == N -> Sep = '' ; Sep = ',' ),
             format(Out, '  {"id": "TouchingSituation_~w", "type": "TouchingSituation", "start": ~w, "end": ~w, "inContact": ["Obj_~w", "Table_1"]}~w~n',
                    [I, T0, S, I, Sep])
           )),
    format(Out, ' ]}~n', []).

class_of(I, 'Bowl') :- I mod 2 =:= 0, !.
class_of(_, 'Cup').

write_sample(Out, K) :-
    T is K / 10,
    synthetic_pose(K, [X, Y, Z, QX, QY, QZ, QW]),
    format(Out, '{"timestamp": ~w, "actors": [{"name": "Obj_1", "pos": {"x": ~w, "y": ~w, "z": ~w}, "rot": {"w": ~w, "x": ~w, "y": ~w, "z": ~w}}]}~n',
           [T, X, Y, Z, QW, QX, QY, QZ]).

synthetic_pose(K, [X, Y, 1.0, 0.0, 0.0, 0.0, 1.0]) :-
    X is float(K),
    Y is -float(K).

synthetic_bowl_grasps(_Name, N, Sorted) :-
    findall(Ev-S-E,
            ( between(1, N, I), I mod 2 =:= 0,
              format(atom(Ev), "GraspingSomething_~w", [I]),
              S is float(I), E is I + 0.5 ),
            L),
    msort(L, Sorted).

%!  open_synthetic_store(-Db, +Name, +NEvents, +NSamples) is det.
%
%   Writes a synthetic episode, opens a fresh store as the current store and ingests it.
open_synthetic_store(Db, Name, NEvents, NSamples) :-
    temp_dir(Dir),
    write_synthetic_episode(Dir, Name, NEvents, NSamples),
    temp_store(Db),
    placekb_open(Db, [create(true)]),
    placekb_ingest(Dir, []),
    delete_directory_and_contents(Dir).

remove_store(Db) :-
    forall(member(Suffix, ['', '-wal', '-shm']),
           ( atom_concat(Db, Suffix, F), ( exists_file(F) -> delete_file(F) ; true ) )).

%!  placekb_cli(+Args) is semidet.
%
%   Runs BUILD/placekb with Args ($PLACEKB_BUILD_DIR, else build); fails, printing
%   its stderr, unless it exits 0.
placekb_cli(Args) :-
    (   getenv('PLACEKB_BUILD_DIR', Build) -> true ; Build = build ),
    directory_file_path(Build, placekb, Exe),
    process_create(Exe, Args, [stdout(null), stderr(pipe(Err)), process(Pid)]),
    read_string(Err, _, ErrText),
    close(Err),
    process_wait(Pid, Status),
    (   Status == exit(0)
    ->  true
    ;   format(user_error, "placekb ~w: ~w ~s~n", [Args, Status, ErrText]),
        fail
    ).
