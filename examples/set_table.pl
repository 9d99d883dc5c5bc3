% set_table.pl: a breakfast-table planner that uses only library(placekb).
%
% For each seat round and each object of a setting (by default a bowl, a spoon and a
% cup), it asks placement_costmap/3 where the object goes given every object placed so
% far (with the yaw it was placed at, placed/4), samples one pose from the answer
% (costmap_sample/3 with spread(0.4) unless told otherwise: F = 1 draws from the
% costmap's own density, where about one in five of the thesis CSV's spoons lands more
% than 5 cm (or 20 degrees) from its target beside the bowl (`placekb evaluate`); 0.4
% scales every deviation by 0.4 and still picks each seat in its learned share) and
% places the object there. With the arrangement model (the
% default once learned, SPEC §8) the costmap is the next seat's place setting, anchored
% on what stands there, and the sample never overlaps a placed object. An empty costmap
% (no seat left), a sample that finds no free room, or a type without a model leaves the
% object unplaced; a real planner would fall back to its own heuristics.
%
% Run it on a store with learned models (e.g. the one `placekb demo` makes):
%
%   swipl -p library=prolog -p foreign=build/lib examples/set_table.pl -- \
%         --db placekb-demo/demo.db --seats 4 --seed 1
%
% Options: --db FILE (default $PLACEKB_DB, else placekb.db), --seats N (4), --seed S (0),
% --spread F (0.4; 0 < F =< 1), --objects bowl,spoon,cup, --order given|learned
% (learned: the objects in the order the demonstrations placed them, placement_order/2;
% needs episodes), --model thesis|arrangement, and --kitchen K --human H --context C
% --table T when the store holds several keys. The same seed gives the same plan;
% `placekb evaluate` runs exactly this logic (learner::plan_table, default model) in C++,
% its run r with seed S + r and the same spread (`evaluate --spread`).
%
% As a library: use_module(examples/set_table) gives set_table/4 without running main.
:- module(set_table, [set_table/4]).
:- use_module(library(placekb)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(option)).

:- initialization(set_table_script, main).

%!  set_table(+Seats, +Objects, +Options, -Plan) is det.
%
%   Plan is a list of step(Round, Object, Pose), one per seat round 1..Seats and object
%   of Objects in order, where Pose is pose(X, Y, Yaw) or `none` (nothing placed).
%   Options are passed to placement_costmap/3 (kitchen(K), human(H), model(M), ...),
%   except spread(F), which goes to costmap_sample/3 (default 0.4).
set_table(Seats, Objects, Options0, Plan) :-
    must_be(positive_integer, Seats),
    must_be(list, Objects),
    partition([O]>>(O = spread(_)), Options0, Spread, Query),
    (   Spread = [S|_] -> Options = [S|Query] ; Options = [spread(0.4)|Query] ),
    numlist(1, Seats, Rounds),
    foldl(set_seat(Objects, Options), Rounds, []-Plan, _-[]).

set_seat(Objects, Options, Round, Placed0-Steps0, Placed-Steps) :-
    foldl(place(Round, Options), Objects, Placed0-Steps0, Placed-Steps).

% The accumulator is PlacedSoFar-Difference list of steps.
place(Round, Options, Object, Placed0-[step(Round, Object, Pose)|Steps], Placed-Steps) :-
    propose(Object, Options, Placed0, Pose),
    (   Pose = pose(X, Y, Yaw)
    ->  append(Placed0, [placed(Object, X, Y, Yaw)], Placed)
    ;   Placed = Placed0
    ).

% One sampled pose from the costmap of Object given the placed objects, or `none`.
% Both costmap forms (thesis costmap/2, arrangement costmap/3) are read alike.
% Options = [spread(F)|QueryOptions].
propose(Object, [spread(F)|Options], Placed, Pose) :-
    catch(placement_costmap(Object, [placed(Placed), grid(false)|Options], Costmap),
          error(existence_error(_, _), _),
          Costmap = none),
    (   Costmap \== none,
        costmap_components(Costmap, [_|_]),
        costmap_sample(Costmap, [spread(F)], Pose0)
    ->  Pose = Pose0
    ;   Pose = none
    ).

% ---- the script ------------------------------------------------------------------------

set_table_script :-
    source_file(set_table:set_table(_, _, _, _), This),
    (   current_prolog_flag(associated_file, Main), same_file(This, Main)
    ->  current_prolog_flag(argv, Argv),
        main(Argv)
    ;   true                            % loaded as a library
    ).

main(Argv) :-
    (   parse_args(Argv, Opts)
    ->  true
    ;   format(user_error, "usage: set_table.pl -- [--db FILE] [--seats N] [--seed S] \c
                            [--spread F] [--objects a,b,c] [--order given|learned] \c
                            [--model thesis|arrangement] [--kitchen K] [--human H] \c
                            [--context C] [--table T]~n", []),
        halt(2)
    ),
    (   option(db(Db), Opts) -> true
    ;   getenv('PLACEKB_DB', Db) -> true
    ;   Db = 'placekb.db'
    ),
    option(seats(Seats), Opts, 4),
    option(seed(Seed), Opts, 0),
    option(objects(Objects0), Opts, [bowl, spoon, cup]),
    include([O]>>(functor(O, N, 1), memberchk(N, [kitchen, human, context, table])), Opts, Key),
    include([O]>>(functor(O, model, 1)), Opts, Model),
    option(spread(Spread), Opts, 0.4),
    append([Key, Model, [spread(Spread)]], QueryOptions),
    placekb_open(Db, [read_only(true)]),
    (   option(order(learned), Opts)
    ->  placement_order([objects(Objects0)|Key], Objects)
    ;   Objects = Objects0
    ),
    costmap_seed(Seed),
    set_table(Seats, Objects, QueryOptions, Plan),
    print_plan(Db, Seats, Seed, Plan),
    placekb_close.

parse_args([], []).
parse_args(['--db', F|T], [db(F)|O]) :- !, parse_args(T, O).
parse_args(['--seats', N|T], [seats(V)|O]) :- !, atom_number(N, V), integer(V), V > 0,
    parse_args(T, O).
parse_args(['--seed', N|T], [seed(V)|O]) :- !, atom_number(N, V), integer(V), V >= 0,
    parse_args(T, O).
parse_args(['--spread', N|T], [spread(V)|O]) :- !, atom_number(N, V), V > 0, V =< 1,
    parse_args(T, O).
parse_args(['--objects', L|T], [objects(Os)|O]) :- !, atomic_list_concat(Os, ',', L),
    parse_args(T, O).
parse_args(['--order', W|T], [order(W)|O]) :- !, memberchk(W, [given, learned]),
    parse_args(T, O).
parse_args(['--model', M|T], [model(M)|O]) :- !, memberchk(M, [thesis, arrangement]),
    parse_args(T, O).
parse_args([Flag, V|T], [Opt|O]) :-
    memberchk(Flag-Name, ['--kitchen'-kitchen, '--human'-human, '--context'-context,
                          '--table'-table]),
    !,
    Opt =.. [Name, V],
    parse_args(T, O).

print_plan(Db, Seats, Seed, Plan) :-
    format("set_table: ~w seats from ~w (seed ~w)~n", [Seats, Db, Seed]),
    format("~w ~t~8|~w ~t~16|~w ~t~26|~w ~t~36|~w~n", [seat, object, x, y, yaw]),
    forall(member(step(R, O, P), Plan),
           (   P = pose(X, Y, Yaw)
           ->  format("~w ~t~8|~w ~t~16|~3f ~t~26|~3f ~t~36|~3f~n", [R, O, X, Y, Yaw])
           ;   format("~w ~t~8|~w ~t~16|(no place left)~n", [R, O])
           )),
    aggregate_all(count, member(step(_, _, pose(_, _, _)), Plan), Placed),
    length(Plan, All),
    format("placed ~w of ~w objects~n", [Placed, All]).
