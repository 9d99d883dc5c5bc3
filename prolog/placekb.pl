:- module(placekb,
          [ placekb_open/1,             % +File
            placekb_open/2,             % +File, +Options
            placekb_close/0,
            placekb_close/1,            % +Handle
            placekb_current/1,          % -Handle
            placekb_use/1,              % +Handle
            placekb_store_property/2,   % +Handle, ?Property
            placekb_ingest/2,           % +PathOrList, +Options
            placekb_statistics/1,       % ?Statistic
            % KnowRob / knowrob_robcog compatible
            ep_inst/1,                  % ?Episode
            ep_start_end_time/3,        % ?Episode, ?Start, ?End
            u_occurs/4,                 % ?Episode, ?Event, ?Start, ?End
            u_occurs/5,                 % ?Episode, ?Event, ?Type, ?Start, ?End
            event_type/2,               % ?Event, ?Type
            obj_type/2,                 % ?Instance, ?Type
            acted_on/2,                 % ?Event, ?ObjectType
            object_acted_on/2,          % ?Event, ?Object
            performed_by/2,             % ?Event, ?Agent
            in_contact/3,               % ?Event, ?A, ?B
            supported_by/4,             % ?Object, ?Surface, ?Start, ?End
            actor_pose/4,               % +Episode, +Actor, +Time, -Pose
            actor_traj/6,               % +Episode, +Actor, +Start, +End, +DT, -Poses
            % placements and learned knowledge
            placement/6,                % ?Episode, ?Object, ?Type, -Storage, -Destination, ?Arm
            placekb_learn/1,            % +Options
            placement_component/7,      % ?Key, ?Role, ?Index, ?Weight, ?Mean, ?Cov, ?Yaw
            placement_relation/5,       % ?Key, ?TypeA, ?CompA, ?TypeB, ?CompB
            symbolic_location/3,        % +Type, +Options, -Location
            placement_costmap/3,        % +Type, +Options, -Costmap
            costmap_sample/2,           % +Costmap, -Pose
            costmap_samples/3,          % +Costmap, +N, -Poses
            costmap_value/4,            % +Costmap, +X, +Y, -Value
            costmap_seed/1,             % +Seed
            costmap_components/2,       % +Costmap, -Components
            % the arrangement model (SPEC 8)
            object_footprint/2,         % ?Type, ?Footprint
            placement_seat/3,           % ?Key, ?Index, ?Seat
            placement_order/2           % +Options, -Types
          ]).
:- use_module(library(lists)).
:- use_module(library(apply)).

/** <module> placekb: VR demonstrations as a KnowRob-style knowledge base

This library answers the queries that KnowRob and knowrob_robcog answered for the
placement thesis, from a placekb store (one SQLite file), without ROS or MongoDB.

Loading from a build tree:

    swipl -p library=SRC/prolog -p foreign=BUILD/lib
    ?- use_module(library(placekb)).
    ?- placekb_open('placekb.db'),
       u_occurs(E, Ev, S, T), event_type(Ev, knowrob:'GraspingSomething'),
       acted_on(Ev, knowrob:'Bowl').

As a pack: `pack.pl` at the repository root declares the pack.
`?- pack_install('/path/to/placekb').` builds it with CMake and installs
placekb4pl.so into the pack's `lib/<arch>/` (prolog/CMakeLists.txt). Without
installing, copy `BUILD/lib/placekb4pl.so` to `lib/<arch>/` in the checkout
(`swipl --dump-runtime-variables` prints PLARCH) and attach it with
`?- attach_packs('/path/to/parent-of-checkout', []).`

Conventions:

  - Episodes are atoms holding the episode's name (`u_0`); events and entities are
    atoms holding their log names (`'GraspingSomething_n58J'`, `'Bowl_2Ngr'`).
  - Type arguments are *accepted* as `'GraspingSomething'`, `knowrob:'GraspingSomething'`
    (any prefix), `'knowrob:GraspingSomething'` or the full IRI
    `'http://knowrob.org/kb/knowrob.owl#GraspingSomething'`. Types are *returned* as
    the local name atom, `'GraspingSomething'`. A bound argument is matched in SQL
    and is not unified again, so `event_type(Ev, knowrob:'GraspingSomething')` works.
  - Times are floats in seconds. A missing value (an event without end time, a
    placement without surface or pose, CSV rows without episode or object) is the
    atom `'NIL'`, the thesis CSV's convention.
  - Nondeterministic predicates push their bound arguments into SQL, enumerate rows
    lazily and free their statement when exhausted or cut.
  - All predicates use the *current store* (placekb_open/1,2 sets it). Without one
    they raise existence_error(placekb_store, current).
  - Errors are ISO-style: type_error/2, domain_error/2, existence_error/2,
    permission_error/3, or error(placekb_error(Message), _). The context is
    context(placekb:Name/Arity, Message) of the foreign predicate that raised it.
  - Options are lists of Name(Value) (or Name = Value), read by the foreign side the
    way library(option) reads them: the first occurrence of an option wins, options of
    other names are ignored. An element that is no option raises
    type_error(option, Element); a partial or cyclic list type_error(list, List).
  - Each Prolog thread reads through its own SQLite connection to the current store,
    opened on first use, so threads query in parallel.
*/

:- use_foreign_library(foreign(placekb4pl)).

%!  placekb_learn(+Options) is det.
%
%   Fits the placement models of the current store (SPEC §4), refitting only the models
%   whose input changed. Options: criterion(silhouette|bic), max_components(N),
%   min_samples(N), seed(S), frame(map|surface), storage_components(N), force(Bool),
%   report(-learn_report(Refit, Reused, Removed)).

%!  placement_component(?Key, ?Role, ?Index, ?Weight, ?Mean, ?Cov, ?Yaw) is nondet.
%
%   A learned component: Key = key(Kitchen, Human, Context, Table, Type) (Type may be an
%   alias), Role = storage or destination, Mean = mean(X,Y), Cov = cov(XX,XY,YY),
%   Yaw = yaw(Mu, Kappa). Weights of one model sum to 1.

%!  placement_relation(?Key, ?TypeA, ?CompA, ?TypeB, ?CompB) is nondet.
%
%   Destination component CompA of TypeA relates to the component CompB of TypeB with
%   the nearest mean ("A i <-> B j"). Key is key(Kitchen, Human, Context, Table, TypeA);
%   key(Kitchen, Human, Context, Table) is accepted too.

%!  placement_costmap(+Type, +Options, -Costmap) is det.
%
%   The placement query for Type (a VR type such as 'SpoonSoup', an alias such as
%   spoon, or knowrob:'SpoonSoup'). Two models answer it (option model/1):
%
%     - model(arrangement), the default for destinations once `placekb learn` has fitted
%       the arrangement model for the key and Type (SPEC §8): the seats still lacking a
%       Type (seats that hold placed objects first, else every empty seat; none left:
%       costmap([], none, Keepout)), Type's seat-relative model placed in each seat's
%       frame and conditioned on what is placed there (the spoon follows the bowl that
%       is there). Costmap is costmap(Components, Grid, keepout(Footprint, Placed)):
%       Footprint is Type's own (circle(D) or box(L, W)), Placed =
%       [placed(PType, X, Y, Yaw, PFootprint), ...] every placed object (a box placed
%       without a yaw is its circumscribed circle). Grid cells where the new object would
%       overlap a placed one are 0. A placed object that no seat explains anchors
%       nothing: option ignored(L) lists it.
%     - model(thesis): exactly SPEC §5, described below; also what role(storage) and
%       types the arrangement has no model of get by default.
%
%   Placed objects are placed(Type, X, Y) or placed(Type, X, Y, Yaw); a coordinate that
%   is NaN or infinite raises type_error(number, X).
%
%   The thesis model's Costmap is costmap(Components, Grid) with
%   Components = [component(I, W, mean(X,Y), cov(XX,XY,YY), yaw(Mu,Kappa)), ...] (I is
%   the model's component index, W renormalised over the list) and
%   Grid = grid(OriginX, OriginY, Resolution, Cols, Rows, RowLists): RowLists is a list
%   of Rows rows of Cols floats, row 0 = lowest y, origin = corner of cell (0,0), max 1.
%   Grid is `none` with grid(false) and for the empty costmap costmap([], none), which
%   means nothing is left (not an error). Options:
%     - kitchen(K), human(H), context(C), table(T): the key; an omitted part defaults to
%       the only stored value, several raise placekb_error listing them.
%     - role(storage|destination) (default destination)
%     - placed([placed(Type, X, Y), ...]): objects already on the table (map frame).
%       Placed types without a model are ignored.
%     - resolution(R) (default 0.01 m), grid(Bool) (default true)
%     - weights(learned|uniform) (default learned; thesis model)
%     - model(thesis|arrangement), ignored(-List) (see above)
%   Errors: existence_error(placekb_type, Type) for an unknown type or one without a
%   model; type_error(placed, P) / type_error(number, X) / type_error(list, L) for a
%   malformed placed list; domain_error(placekb_role, R), domain_error(positive_number,
%   R), domain_error(placekb_weights, W).

%!  symbolic_location(+Type, +Options, -Location) is det.
%
%   The surface Type is put on (destination) or kept in (role(storage)), from the
%   learned model. Options kitchen/human/context/table/role as for placement_costmap/3.

%!  costmap_sample(+Costmap, -Pose) is semidet.
%
%   Pose = pose(X, Y, Yaw): one draw (component by weight, 2-D normal, von Mises yaw)
%   from this thread's sampler (seeded 0 at thread start; see costmap_seed/1). Fails for
%   an empty costmap. For an arrangement costmap (costmap/3) the draw comes from the
%   costmap's density raised to the power 4 (covariances / 4, kappa * 4: where the
%   demonstrations agree), and a pose whose footprint overlaps a placed object is
%   redrawn, at most 200 times; then it fails.

%!  costmap_components(+Costmap, -Components) is det.
%
%   The Components of either costmap form, costmap(Components, Grid) (model thesis) or
%   costmap(Components, Grid, Keepout) (model arrangement).

%!  object_footprint(?Type, ?Footprint) is nondet.
%
%   Footprint is the outline of Type on the table, circle(Diameter) or box(Length, Width)
%   (Length along the object's yaw), metres, from the store's `footprints` table
%   (built-in defaults; `placekb footprint set|import`). A bound Type may be an alias
%   (one answer per VR type) or a type without a row (the fallback `*`, a 10 cm circle).
%   Unbound, it enumerates the rows, `'*'` included.

%!  placement_seat(?Key, ?Index, ?Seat) is nondet.
%
%   A learned seat of the arrangement model: Key = key(Kitchen, Human, Context, Table),
%   Index 0.., Seat = seat(X, Y, Facing), Facing the direction from the person into the
%   table (radians). Seats are learned by `placekb learn` from the dish and cutlery
%   placements (SPEC §8).

%!  placement_order(+Options, -Types) is det.
%
%   Types (VR types) in the order the key's episodes placed them: by the mean rank of
%   each type's first placement in each episode. Options kitchen(K), human(H),
%   context(C), table(T) as for placement_costmap/3. Raises
%   existence_error(placekb_episodes, Key) for a key without episodes (a CSV import has
%   no placing order).

%!  costmap_samples(+Costmap, +N, -Poses) is det.
%
%   N poses as costmap_sample/2 draws them; [] for an empty costmap.

%!  costmap_seed(+Seed) is det.
%
%   Reseeds this thread's sampler: the same seed gives the same poses afterwards.

%!  costmap_value(+Costmap, +X, +Y, -Value) is det.
%
%   The mixture density at (X, Y) scaled like the costmap's grid (divided by its
%   maximum cell's density; capped at 1). With Grid = none the scale is the mixture's
%   highest mode. 0.0 for an empty costmap, and for an arrangement costmap where the new
%   object at (X, Y) would overlap a placed one.


%!  placekb_open(+File) is det.
%!  placekb_open(+File, +Options) is det.
%
%   Opens the store File (created and migrated when it is opened read-write) and makes
%   it the current store. Options:
%
%     - read_only(+Bool)
%       Open without write access (default `false`).
%     - handle(-Handle)
%       Unify Handle with the store's `placekb_store` blob, for placekb_use/1,
%       placekb_close/1 and placekb_store_property/2.
%
%   `:memory:` is refused (domain_error): every thread has its own connection.
%   placekb_open/2 is foreign (store4pl.cpp).

placekb_open(File) :-
    placekb_open(File, []).

%!  placekb_close is det.
%
%   Closes the current store. Afterwards queries raise
%   existence_error(placekb_store, current) until a store is opened again.
%   Succeeds when no store is open.

%!  placekb_close(+Handle) is det.
%
%   Closes the store Handle; a closed handle raises existence_error when it is used.

%!  placekb_current(-Handle) is det.
%
%   Handle is the current store; existence_error when there is none.

%!  placekb_use(+Handle) is det.
%
%   Makes the open store Handle the current store.

%!  placekb_store_property(+Handle, ?Property) is nondet.
%
%   Property is one of path(File), read_only(Bool), open(Bool).

placekb_store_property(Handle, Property) :-
    '$placekb_store_info'(Handle, Path, ReadOnly, Open),
    member_or_check(Property, [path(Path), read_only(ReadOnly), open(Open)]).

% Deterministic for a bound property name.
member_or_check(X, List) :-
    (   nonvar(X)
    ->  memberchk(X, List)
    ;   member(X, List)
    ).

%!  placekb_statistics(?Statistic) is nondet.
%
%   Debug counters: open_cursors(N) (cursors of suspended nondeterministic queries, in
%   all threads), statements(N) (prepared statements on this thread's connection,
%   including pooled ones), pooled_statements(N), sqlite_memory(Bytes) (SQLite's
%   allocations) and rss(Bytes) (the process's resident set: swipl may use tcmalloc,
%   so malloc statistics are not available).

placekb_statistics(Statistic) :-
    '$placekb_statistics'(Cursors, Statements, Pooled, SqliteMemory, Rss),
    member_or_check(Statistic, [ open_cursors(Cursors),
                                 statements(Statements),
                                 pooled_statements(Pooled),
                                 sqlite_memory(SqliteMemory),
                                 rss(Rss)
                               ]).

%!  placekb_ingest(+PathOrList, +Options) is det.
%
%   Ingests RobCoG logs (files or directories) into the current store, then extracts
%   the placements of the new episodes. Options:
%
%     - kitchen(K), human(H), context(C), table(T)
%       Key values for logs that name none (defaults KITCHEN, UNKNOWN, UNKNOWN, UNKNOWN).
%     - replace(Bool)
%       Replace an episode whose content changed (default false: an error).
%     - keep_going(Bool)
%       Report and skip bad episodes (default false: the first one raises an error).
%     - report(-Report)
%       Report is a list of episode(Name, Status, Events, Samples), Status one of
%       `added`, `unchanged`, `replaced` or failed(Message).
%
%   Failed episodes under keep_going(true) are also printed as warnings.

placekb_ingest(PathOrList, Options) :-
    '$placekb_ingest'(PathOrList, Options, Report),   % ingest4pl.cpp
    forall(member(episode(Name, failed(Msg), _, _), Report),
           print_message(warning, format("placekb: episode ~w skipped: ~w", [Name, Msg]))).

%!  ep_inst(?Episode) is nondet.
%
%   Episode is the name of a stored episode, in ingest order.

%!  ep_start_end_time(?Episode, ?Start, ?End) is nondet.
%
%   Start and End of Episode: the logged ones, else the extent of its events.

%!  u_occurs(?Episode, ?Event, ?Start, ?End) is nondet.
%!  u_occurs(?Episode, ?Event, ?Type, ?Start, ?End) is nondet.
%
%   Event of Episode occurs from Start to End (seconds), in (episode, start) order.

%!  event_type(?Event, ?Type) is nondet.
%
%   Event is of Type (local name, e.g. 'GraspingSomething').

%!  obj_type(?Instance, ?Type) is nondet.
%
%   Instance (an entity or an event) is of Type: entities first, then events.

%!  acted_on(?Event, ?ObjectType) is nondet.
%
%   As in knowrob_robcog: the object Event acts on (objectActedOn) is of ObjectType.

%!  object_acted_on(?Event, ?Object) is nondet.
%!  performed_by(?Event, ?Agent) is nondet.

%!  in_contact(?Event, ?A, ?B) is nondet.
%
%   A and B are in contact during Event (inContact); symmetric, so each pair appears
%   in both orders.

%!  supported_by(?Object, ?Surface, ?Start, ?End) is nondet.
%
%   Object rests on Surface from Start to End (a SupportedBySituation).

%!  actor_pose(+Episode, +Actor, +Time, -Pose) is semidet.
%
%   Pose = [X,Y,Z,QX,QY,QZ,QW] is the latest pose sample of Actor at or before Time.
%   Fails when Actor has no sample by Time; existence_error(episode, Episode) or
%   existence_error(actor, Actor) for unknown names.

%!  actor_traj(+Episode, +Actor, +Start, +End, +DT, -Poses) is det.
%
%   Poses is a list of pose(T, [X,Y,Z,QX,QY,QZ,QW]) for T = Start, Start+DT, ... =< End,
%   each the pose at T in the sense of actor_pose/4; times before Actor's first sample
%   are left out. domain_error(positive_number, DT) unless DT > 0.

%!  placement(?Episode, ?Object, ?Type, -Storage, -Destination, ?Arm) is nondet.
%
%   One extracted (or CSV-imported) placement: Storage = storage(Surface, X, Y, Yaw),
%   Destination = destination(Surface, X, Y, Yaw) in the map frame, Arm is 'LEFT' or
%   'RIGHT'. Missing values are 'NIL'. Type may be a VR type or an alias (bowl).

%!  '$placekb_cli_main' is det.
%
%   Driver of `placekb query 'GOAL'`: argv ends in DbFile, Goal and MaxSolutions (0 =
%   all). Prints each solution's bindings as `Var = Value` lines, solutions separated
%   by blank lines, `true` for a solution without bindings, or `false`; halts with 0
%   on success, 1 on failure or error.

'$placekb_cli_main' :-
    current_prolog_flag(argv, Argv),
    append(_, [Db, GoalText, MaxText], Argv),
    !,
    atom_number(MaxText, Max),
    catch(cli_run(Db, GoalText, Max, Status), E,
          ( print_message(error, E), Status = 1 )),
    halt(Status).
'$placekb_cli_main' :-
    format(user_error, "usage: placekb query GOAL~n", []),
    halt(2).

cli_run(Db, GoalText, Max, Status) :-
    placekb_open(Db),
    term_string(Goal, GoalText, [variable_names(Bindings)]),
    nb_setval(placekb_cli_count, 0),
    forall(limited(Max, user:Goal),
           print_solution(Bindings)),
    nb_getval(placekb_cli_count, N),
    (   N =:= 0
    ->  format("false~n"), Status = 1
    ;   Status = 0
    ).

limited(0, Goal) :- !, call(Goal).
limited(Max, Goal) :- limit(Max, Goal).

print_solution(Bindings) :-
    nb_getval(placekb_cli_count, N0),
    N is N0 + 1,
    nb_setval(placekb_cli_count, N),
    (   N > 1 -> nl ; true ),
    exclude(anonymous, Bindings, Named),
    (   Named == []
    ->  format("true~n")
    ;   forall(member(Name = Value, Named),
               format("~w = ~q~n", [Name, Value]))
    ).

anonymous(Name = _) :- sub_atom(Name, 0, _, _, '_').
