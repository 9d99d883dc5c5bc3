% examples/set_table.pl on generated demonstrations (placekb generate, ingest, learn via
% the CLI): the planner places every object of every seat on the island table, four
% bowls at four different seats, each spoon to the right of its round's bowl, and the
% same seed gives the same plan.
%
% Expected geometry comes from issue 6 (the table) and docs/generator.md (the seats and
% their facing directions), not from the planner or the learner.
:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(process)).
:- use_module(library(readutil)).
:- use_module(library(filesex)).
:- use_module(library(placekb)).
:- use_module(placekb_test_util).

:- (   getenv('PLACEKB_SOURCE_DIR', Src) -> true ; Src = '.' ),
   directory_file_path(Src, 'examples/set_table', Planner),
   use_module(Planner).

setup :-
    temp_dir(Dir),
    temp_store(Db),
    directory_file_path(Dir, episodes, Eps),
    placekb_cli([generate, '--out', Eps, '--episodes', '36', '--seed', '11']),
    placekb_cli(['--db', Db, ingest, Eps]),
    placekb_cli(['--db', Db, learn]),
    nb_setval(set_table_test, Dir-Db),
    placekb_open(Db, [read_only(true)]).

cleanup :-
    placekb_close,
    nb_getval(set_table_test, Dir-Db),
    delete_directory_and_contents(Dir),
    forall(member(Suffix, ['', '-wal', '-shm']),
           ( atom_concat(Db, Suffix, F), ( exists_file(F) -> delete_file(F) ; true ) )).

% The island table (issue 6) and the generator's seats: name, x, y, facing.
table(-1.32, -0.515, 0.565, 3.02).
seat(right_bottom, -0.670, 1.055, Pi) :- Pi is pi.
seat(right_top, -0.681, 1.772, Pi) :- Pi is pi.
seat(bottom_end, -0.910, 0.684, H) :- H is pi/2.
seat(left_bottom, -1.148, 0.994, 0.0).

nearest_seat(X, Y, Seat) :-
    findall(D-S, ( seat(S, SX, SY, _), D is (SX-X)**2 + (SY-Y)**2 ), Ds),
    min_member(_-Seat, Ds).

plan(Seed, Plan) :-
    costmap_seed(Seed),
    set_table(4, [bowl, spoon, cup], [], Plan).

:- begin_tests(set_table, [setup(setup), cleanup(cleanup)]).

test(every_object_placed_on_the_table) :-
    plan(1, Plan),
    length(Plan, 12),
    table(X0, X1, Y0, Y1),
    forall(member(step(_, _, P), Plan),
           ( assertion(P = pose(_, _, _)),
             P = pose(X, Y, _),
             assertion((X >= X0, X =< X1, Y >= Y0, Y =< Y1)) )).

test(four_bowls_at_four_seats) :-
    plan(1, Plan),
    findall(S, ( member(step(_, bowl, pose(X, Y, _)), Plan), nearest_seat(X, Y, S) ), Seats),
    sort(Seats, Distinct),
    assertion(length(Distinct, 4)).

% Right of a seat facing F is (sin F, -cos F). The generator puts the spoon 13 cm to the
% right; the planner samples bowl and spoon independently from their components, so allow
% up to 25 cm and ask for the right half-plane, within 45 degrees of "right".
test(spoon_right_of_its_bowl) :-
    forall(member(Seed, [1, 2, 3]),
           ( plan(Seed, Plan),
             forall(member(step(R, spoon, pose(SX, SY, _)), Plan),
                    ( memberchk(step(R, bowl, pose(BX, BY, _)), Plan),
                      nearest_seat(BX, BY, Seat),
                      seat(Seat, _, _, F),
                      DX is SX - BX, DY is SY - BY,
                      Right is DX*sin(F) - DY*cos(F),
                      Fwd is DX*cos(F) + DY*sin(F),
                      Dist is sqrt(DX*DX + DY*DY),
                      assertion(Right > abs(Fwd)),
                      assertion(Dist < 0.25) )) )).

test(same_seed_same_plan) :-
    plan(7, A),
    plan(7, B),
    plan(8, C),
    assertion(A == B),
    assertion(A \== C).

test(unknown_object_is_left_unplaced) :-
    costmap_seed(1),
    set_table(1, [bowl, no_such_thing], [], Plan),
    assertion(Plan = [step(1, bowl, pose(_, _, _)), step(1, no_such_thing, none)]).

:- end_tests(set_table).
