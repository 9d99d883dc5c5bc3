% library(placekb): the exports, the PlDoc of every predicate and the option handling.
% One long file on purpose, as rocksdb4pl's rocksdb.pl: the module's documentation and its
% option defaults stay beside the exports they describe; the foreign code is split by
% concern in prolog/*4pl.cpp.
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
            in_contact/3,               % ?Event, ?TypeA, ?TypeB
            objects_in_contact/3,       % ?Event, ?A, ?B
            only_in_contact/3,          % ?Event, ?TypeA, ?TypeB
            supported_by/4,             % ?Object, ?Surface, ?Start, ?End
            actor_pose/4,               % +Episode, +Actor, +Time, -Pose
            actor_traj/6,               % +Episode, +Actor, +Start, +End, +DT, -Poses
            u_occurs/2,                 % ?Episode, ?Event
            u_acted_on/2,               % ?Event, ?Object
            u_task_context/2,           % ?Event, ?TaskContext
            ep_tag/2,                   % ?Episode, ?Tag
            u_inst_name/2,              % ?Class, ?Name
            owl_subclass_of/2,          % ?Sub, ?Super
            % KnowRob temporal.pl / comp_temporal
            time_term/2,                % +Time, -Seconds
            time_between/3,             % +T, +T0, +T1
            time_between/2,             % +T, +Interval
            interval/2,                 % ?I, ?Interval
            interval_start/2,           % ?I, ?Start
            interval_end/2,             % ?I, ?End
            interval_before/2,          % ?I0, ?I1
            interval_after/2,           % ?I0, ?I1
            interval_during/2,          % ?I0, ?I1
            interval_overlaps/2,        % ?I0, ?I1
            comp_duration/2,            % ?I, -Duration
            % triples of the ingested OWL files
            placekb_rdf/3,              % ?S, ?P, ?O
            placekb_rdf_export/1,       % +Episode
            % placements and learned knowledge
            placement/6,                % ?Episode, ?Object, ?Type, -Storage, -Destination, ?Arm
            placekb_learn/1,            % +Options
            placement_component/7,      % ?Key, ?Role, ?Index, ?Weight, ?Mean, ?Cov, ?Yaw
            placement_relation/5,       % ?Key, ?TypeA, ?CompA, ?TypeB, ?CompB
            symbolic_location/3,        % +Type, +Options, -Location
            placement_costmap/3,        % +Type, +Options, -Costmap
            costmap_sample/2,           % +Costmap, -Pose
            costmap_sample/3,           % +Costmap, +Options, -Pose
            costmap_samples/3,          % +Costmap, +N, -Poses
            costmap_samples/4,          % +Costmap, +N, +Options, -Poses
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
  - Type arguments of the KnowRob predicates (SPEC §9): a prefixed name
    `knowrob:'GraspingSomething'` or a full IRI matches exactly that class (so
    `knowrob_u:'TouchingSituation'` matches nothing in logs that use knowrob_sim:);
    a plain atom `'GraspingSomething'` matches by local name. Prefixes are those the
    ingested OWL files declare, then SWI-Prolog's and KnowRob's usual ones (knowrob,
    knowrob_sim, knowrob_u, log). Types without a namespace (JSON, CSV logs) match by
    local name whatever the prefix. With ontologies ingested (`placekb ingest
    knowrob.owl`), a *bound* type also matches its subclasses, as rdfs_individual_of/2;
    an *unbound* type enumerates the one asserted type of each instance. Types are
    *returned* as the local name atom, `'GraspingSomething'`. A bound argument is
    matched in SQL and is not unified again.
  - Instances and events are accepted as local names (`'Bowl_10xN6'`), `log:'Bowl_10xN6'`
    or full IRIs, and returned as local names. An episode argument accepts the
    episode's name (`u_0`) or its experiment individual (`'UnrealExperiment_xRyo'`, in
    any of those forms); episodes are returned as names.
  - Times are accepted as seconds or KnowRob timepoint names (`'timepoint_40.054924'`,
    `log:'timepoint_40.054924'` or the IRI) and returned as seconds.
  - Conjunctions of these predicates written in a file (or given to `placekb query`)
    are compiled by goal expansion into one SQL join where they can be (see
    placekb_join/2 below); the answers are the same as goal by goal.
  - Type names and aliases. The *placement* predicates (placement/6,
    placement_component/7, placement_relation/5, symbolic_location/3,
    placement_costmap/3) resolve CRAM aliases through the
    store's alias table (`bowl`, `BOWL` -> 'BowlLarge'; `placekb alias list`), as
    CRAM's costmap client expects, and also to the stored types that have the name as
    one of their words (`spoon` -> a kitchen's 'Spoon', 'TeaSpoon'; words split at case
    changes, digits and separators), so that another kitchen's names need no alias. The *KnowRob* predicates (ep_inst/1 ... actor_traj/6:
    event_type/2, obj_type/2, acted_on/2, ...) keep KnowRob's naming (above) and match the
    logged class names only, so `obj_type(O, bowl)` finds nothing while
    `placement(_, _, bowl, _, _, _)` finds the BowlLarge placements: that is expected.
    Where an alias stands for several VR types (cup -> Cup, GlassRound, GlassTall), the
    queries use the one with a model under the key that was fitted on the most
    placements; option resolved(T) of symbolic_location/3 and placement_costmap/3 says
    which.
  - Times are floats in seconds. A missing value (an event without end time, a
    placement without surface or pose, CSV rows without episode or object) is the
    atom `'NIL'`, the thesis CSV's convention.
  - Nondeterministic predicates push their bound arguments into SQL, enumerate rows
    lazily and free their statement when exhausted or cut.
  - All predicates use the *current store* (placekb_open/1,2 sets it). Without one
    they raise existence_error(placekb_store, current).
  - Errors are ISO-style: type_error/2, domain_error/2, existence_error/2,
    permission_error/3, or error(placekb_error(Message), _). The context is
    context(placekb:Name/Arity, Message), Name/Arity the predicate called (e.g.
    placekb_ingest/2). print_message/2 prints them as one line (prolog:message//1 below).
  - Options are lists of Name(Value) (or Name = Value), read by the foreign side the
    way library(option) reads them: the first occurrence of an option wins. Every option
    list is checked (SPEC §11): an option the predicate does not take (a misspelt
    place([...]) for placed([...])) raises domain_error(placekb_option, Option) in the
    context of the predicate called, with a message that lists the options it takes.
    An element that is no option raises type_error(option, Element); a partial or
    cyclic list type_error(list, List).
  - Each Prolog thread reads through its own SQLite connection to the current store,
    opened on first use, so threads query in parallel.
*/

:- use_foreign_library(foreign(placekb4pl)).

%!  placekb_learn(+Options) is det.
%
%   Fits the placement models of the current store (SPEC §4), refitting only the models
%   whose input changed. Options: criterion(silhouette|bic), max_components(N) (1..1000),
%   min_samples(N) (>= 1), seed(S) (0..2^64-1), frame(map|surface) (storage models are
%   always learned in the map frame), storage_components(N) (0..1000), force(Bool),
%   replace(Bool), include_outside(Bool), report(-learn_report(Refit, Reused, Removed)).
%   include_outside(Bool) (default false): placements with an end outside their surface's
%   stored extent by more than half their footprint's longest side (a unit slip, SPEC
%   §11) are left out of learning unless include_outside(true), as `placekb learn` leaves
%   them out unless --include-outside; any other option raises
%   domain_error(placekb_option, O).
%
%   replace(Bool) (default false): models whose type no longer has min_samples usable
%   placements are removed only with replace(true); without it the call raises
%   error(placekb_error(Msg), _) naming the models it would remove, and changes nothing
%   (SPEC §11). Refitting a model from changed placements is not a replacement.
%   An integer option outside its range raises domain_error(between(Lo, Hi), N).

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
%   spoon, or knowrob:'SpoonSoup'; aliases resolve as the module documentation says).
%   Two models answer it (option model/1):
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
%   is NaN or infinite raises type_error(number, X). The yaw matters to the arrangement
%   model only (it turns a box footprint's keep-out); under model(thesis) it is a no-op:
%   the thesis's relations use positions (SPEC §5), so placed/4 answers what placed/3
%   does.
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
%     - weights(learned|uniform) (default learned; uniform: 1/N each, under either model)
%     - resolved(-T): T is unified with the VR type the query used (spoon -> 'SpoonSoup'
%       on the thesis data), under either model; the Costmap term does not carry it.
%     - model(thesis|arrangement), ignored(-List) (see above)
%   Any other option raises domain_error(placekb_option, O).
%   Errors: existence_error(placekb_type, Type) for an unknown type or one without a
%   model; type_error(placed, P) / type_error(number, X) / type_error(list, L) for a
%   malformed placed list; domain_error(placekb_role, R), domain_error(positive_number,
%   R), domain_error(placekb_weights, W).

%!  symbolic_location(+Type, +Options, -Location) is det.
%
%   The surface Type is put on (destination) or kept in (role(storage)), from the
%   learned model. Type may be an alias (cup). Options kitchen/human/context/table/role
%   and resolved(-T) (the VR type used, e.g. 'GlassRound' for cup) as for
%   placement_costmap/3; any other (placed/1 included) raises
%   domain_error(placekb_option, O).

%!  costmap_sample(+Costmap, -Pose) is semidet.
%
%   Pose = pose(X, Y, Yaw): one draw from this thread's sampler (seeded 0 at thread
%   start; see costmap_seed/1): a component chosen by its weight, the position from its
%   2-D normal, the yaw from its von Mises. Many samples follow the density the costmap
%   describes: with nothing masked, each component's share of them is its weight. Fails
%   for an empty costmap. For an arrangement costmap (costmap/3) a draw whose footprint
%   overlaps a placed object is rejected as a whole and drawn again, component included,
%   so the poses follow the density restricted to the free space; after 200 rejected
%   draws it fails. The same as costmap_sample(Costmap, [], Pose).

%!  costmap_sample(+Costmap, +Options, -Pose) is semidet.
%
%   As costmap_sample/2, with Options:
%
%     - spread(+F)
%       0 < F =< 1 (default 1): every component's standard deviations are scaled by F
%       (covariance times F^2) and its yaw's too (von Mises kappa divided by F^2); the
%       component is still chosen by its weight. For a planner that wants tighter poses
%       than the demonstrations show.
%
%   Raises type_error(number, F) for a non-number F, domain_error(placekb_spread, F)
%   for F outside (0, 1], and domain_error(placekb_option, O) for any other option O.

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
%   context(C), table(T) as for placement_costmap/3, and objects(Names): sort those names
%   (aliases such as bowl) by the rank of the types they stand for instead (names without
%   a rank last); any other raises domain_error(placekb_option, O). Raises
%   existence_error(placekb_episodes, Key) for a key without episodes (a CSV import has
%   no placing order).

%!  costmap_samples(+Costmap, +N, -Poses) is det.
%
%   N poses as costmap_sample/2 draws them; [] for an empty costmap. Under a keep-out a
%   pose that finds no room ends the list early.

%!  costmap_samples(+Costmap, +N, +Options, -Poses) is det.
%
%   N poses as costmap_sample/3 draws them with Options (spread(F)); otherwise as
%   costmap_samples/3.

%!  costmap_seed(+Seed) is det.
%
%   Reseeds this thread's sampler: the same seed gives the same poses afterwards. Seed
%   is an integer in 0..2^64-1 (domain_error(between(0, 18446744073709551615), Seed)
%   otherwise).

%!  costmap_value(+Costmap, +X, +Y, -Value) is det.
%
%   The mixture density at (X, Y) scaled like the costmap's grid (divided by its
%   maximum cell's density; capped at 1). With Grid = none the scale is the mixture's
%   highest mode. 0.0 for an empty costmap, and for an arrangement costmap where the new
%   object at (X, Y) would overlap a placed one.


%!  placekb_open(+File) is det.
%!  placekb_open(+File, +Options) is det.
%
%   Opens the store File and makes it the current store. File must exist unless
%   create(true) is given: a mistyped name raises an error instead of making a new,
%   empty store. Opened read-write, an older schema is migrated; opened read-only,
%   nothing is written (SPEC §11). Options:
%
%     - read_only(+Bool)
%       Open without write access (default `false`). Works on a store this process may
%       not write (a read-only file or directory); placekb_ingest/2 and placekb_learn/1
%       then raise permission_error(modify, placekb_store, Handle).
%     - create(+Bool)
%       Create File when it does not exist (default `false`); ignored with
%       read_only(true).
%     - handle(-Handle)
%       Unify Handle with the store's `placekb_store` blob, for placekb_use/1,
%       placekb_close/1 and placekb_store_property/2.
%
%   Any other option raises domain_error(placekb_option, O).
%
%   Errors, each with a message naming File in the context:
%     - existence_error(placekb_store, File): File does not exist (without create(true)),
%       or its directory does not.
%     - domain_error(placekb_store_file, File): File is a directory; `:memory:` is
%       refused too, as every thread has its own connection.
%     - permission_error(open, placekb_store, File): opened read-write, but this process
%       may not write File or its directory (open it with read_only(true)).
%     - placekb_error(Msg): File is no SQLite database, is damaged, or has a newer schema.
%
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
%       `added`, `unchanged`, `replaced` or failed(Message), followed by one
%       ontology(FileName, Status, Classes) per ontology file (SPEC §9), Status one of
%       `added`, `unchanged`, `replaced`.
%
%   Any other option raises domain_error(placekb_option, O). Failed episodes under
%   keep_going(true) are also printed as warnings.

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
%   Instance (an entity or an event) is of Type: entities first, then events. Type is a
%   logged class (KnowRob's naming): aliases do not apply, so obj_type(O, bowl) fails
%   where placement/6 and the costmap predicates take bowl for 'BowlLarge'.

%!  acted_on(?Event, ?ObjectType) is nondet.
%
%   As in knowrob_robcog: the object Event acts on (objectActedOn) is of ObjectType.

%!  object_acted_on(?Event, ?Object) is nondet.
%!  performed_by(?Event, ?Agent) is nondet.

%!  in_contact(?Event, ?TypeA, ?TypeB) is nondet.
%
%   knowrob_sim_games's in_contact/3: two distinct objects in contact during Event
%   (inContact) are of TypeA and TypeB (classes, matched as type arguments are).
%   Symmetric: one answer per ordered pair of the event's inContact objects, so with
%   subclass matching an event can come twice. (Before SPEC §9 this took the objects
%   themselves: that is objects_in_contact/3 now.)

%!  objects_in_contact(?Event, ?A, ?B) is nondet.
%
%   A and B (instances) are in contact during Event; each pair in both orders.

%!  only_in_contact(?Event, ?TypeA, ?TypeB) is nondet.
%
%   As knowrob_sim_games documents it ("Obj 1 is only in contact with Obj 2"): in Event,
%   an object of TypeA touches exactly one other object, and that object is of TypeB.
%   Event may be unbound (enumerated). One answer per such object of TypeA.

only_in_contact(Ev, TypeA, TypeB) :-
    objects_in_contact(Ev, A, B),
    \+ ( objects_in_contact(Ev, A, C), C \== B ),
    obj_type(A, TypeA),
    obj_type(B, TypeB).

%!  supported_by(?Object, ?Surface, ?Start, ?End) is nondet.
%
%   Object rests on Surface from Start to End (a SupportedBySituation).

%!  actor_pose(+Episode, +Actor, +Time, -Pose) is semidet.
%
%   Pose = [X,Y,Z,QX,QY,QZ,QW] is the latest pose sample of Actor at or before Time
%   (seconds or a timepoint name, as u_occurs/4 of KnowRob returns them; KnowRob's Java
%   returns w first, placekb keeps CRAM's order).
%   Fails when Actor has no sample by Time; existence_error(episode, Episode) or
%   existence_error(actor, Actor) for unknown names.

%!  actor_traj(+Episode, +Actor, +Start, +End, +DT, -Poses) is det.
%
%   Poses is a list of pose(T, [X,Y,Z,QX,QY,QZ,QW]) for T = Start, Start+DT, ... =< End,
%   each the pose at T in the sense of actor_pose/4; times before Actor's first sample
%   are left out. domain_error(positive_number, DT) unless DT > 0.

%!  u_occurs(?Episode, ?Event) is nondet.
%
%   Event occurs in Episode (knowrob_robcog's subAction form).

u_occurs(Episode, Event) :-
    u_occurs(Episode, Event, _, _).

%!  u_acted_on(?Event, ?Object) is nondet.
%
%   The instance Event acts on (objectActedOn); the same as object_acted_on/2.

%!  u_task_context(?Event, ?TaskContext) is nondet.
%
%   TaskContext is the atom the log gives Event as knowrob:taskContext
%   ('Grasp_Bowl_10xN6', 'Contact-Sink_10pWA5-Spoon_417eUt').

%!  ep_tag(?Episode, ?Tag) is nondet.
%
%   Tag is the name of Episode (knowrob:experiment in OWL logs, u_0). Episode may be
%   given as its name or its experiment individual; unbound it is the name, as from
%   ep_inst/1.

%!  u_inst_name(?Class, ?Name) is nondet.
%
%   Name is the local name of an instance of Class (the name actor_pose/4 takes).

u_inst_name(Class, Name) :-
    obj_type(Name, Class).

%!  owl_subclass_of(?Sub, ?Super) is nondet.
%
%   Sub is Super or below it in the ingested ontologies (reflexive, transitive over
%   named rdfs:subClassOf; restriction classes and owl:equivalentClass are not
%   followed). At least one argument must be bound (instantiation_error otherwise).
%   Answers are local names.

% ---- temporal.pl (KnowRob kinetic knowrob_common) -----------------------------------

%!  time_term(+Time, -Seconds) is semidet.
%
%   Seconds of a number, a timepoint name ('timepoint_40.054924', log:'timepoint_..',
%   the IRI) or an atom that reads as a number; a list [B,E] or [B] is returned as is.
%   Fails for anything else (KnowRob would return it unparsed).

time_term(T, _) :-
    var(T), !, fail.
time_term(T, T) :-
    number(T), !.
time_term(T, T) :-
    is_list(T), T = [_|_], maplist(number, T), !.
time_term(T, S) :-
    timepoint_seconds(T, S), !.
time_term(T, S) :-
    atom(T),
    catch(atom_number(T, S), _, fail).

timepoint_seconds(T, S) :-
    nonvar(T), T = _:L, !,
    timepoint_seconds(L, S).
timepoint_seconds(T, S) :-
    ( atom(T) ; string(T) ), !,
    atomic_list_concat(Parts, timepoint_, T),
    Parts = [_, _|_],
    last(Parts, Text),
    Text \== '',
    catch(atom_number(Text, S), _, fail),
    number(S).

%!  time_between(+T, +T0, +T1) is semidet.
%!  time_between(+T, +Interval) is semidet.
%
%   T0 =< T =< T1 (inclusive). Each is seconds or a timepoint name; T may be an interval
%   [B,E] (both ends in range) or an event, whose interval must lie in range.
%   time_between(T, [B,E]) is time_between(T, B, E); time_between(T, [B]) is T >= B.
%   instantiation_error for an unbound T (KnowRob loops there).

time_between(T, T0, T1) :-
    must_be(nonvar, T),
    time_value(T0, Lo, start),
    time_value(T1, Hi, end),
    (   time_term(T, V), number(V)
    ->  Lo =< V, V =< Hi
    ;   interval(T, [B|R])
    ->  Lo =< B, B =< Hi,
        ( R = [E] -> Lo =< E, E =< Hi ; true )
    ), !.

time_between(T, [T0, T1]) :- !,
    time_between(T, T0, T1).
time_between(T, [T0]) :- !,
    must_be(nonvar, T),
    time_value(T0, Lo, start),
    (   time_term(T, V), number(V) -> V >= Lo
    ;   interval(T, [B|_]) -> B >= Lo
    ), !.

% A bound of time_between/3: seconds, or the start (end) of an interval.
time_value(T, V, Which) :-
    must_be(nonvar, T),
    (   time_term(T, V0), number(V0)
    ->  V = V0
    ;   interval(T, I)
    ->  ( Which == start -> I = [V|_] ; last(I, V) )
    ).

%!  interval(?I, ?Interval) is nondet.
%
%   Interval is [Start, End] (or [Start] when open) of I: a list is itself, a number or
%   timepoint name T is [T, T], an event or an episode (any accepted name form) its
%   logged span. With I unbound, enumerates every event (the experiments included).

interval(I, Interval) :-
    var(I), !,
    (   u_occurs(_, I, S, E)
    ;   % The experiments: the events u_occurs leaves out (db/experiment.h says which).
        event_type(I, _),
        \+ u_occurs(_, I, _, _),
        ep_start_end_time(I, S, E)
    ),
    Interval = [S, E].
interval(I, I) :-
    is_list(I), !.
interval(I, [I, I]) :-
    number(I), !.
interval(I, [T, T]) :-
    timepoint_seconds(I, T), !.
interval(I, Interval) :-
    (   u_occurs(_, I, S, E)
    ->  true
    ;   ep_start_end_time(I, S, E)
    ->  true
    ),
    !,
    Interval = [S, E].

%!  interval_start(?I, ?Start) is nondet.
%!  interval_end(?I, ?End) is nondet.
%
%   The first (last) element of interval/2; interval_end/2 fails for an open interval.

interval_start(I, S) :-
    interval(I, [S|_]).
interval_end(I, E) :-
    interval(I, [_, E]).

%!  interval_before(?I0, ?I1) is nondet.
%!  interval_after(?I0, ?I1) is nondet.
%
%   I0 ends strictly before I1 starts (after: I0 starts strictly after I1 ends).

interval_before(I0, I1) :-
    interval(I0, [_, E0]),
    interval(I1, [B1|_]),
    E0 < B1.
interval_after(I0, I1) :-
    interval(I0, [B0|_]),
    interval(I1, [_, E1]),
    B0 > E1.

%!  interval_during(?I0, ?I1) is nondet.
%
%   I0 lies inside I1, inclusive: a time T during I1 when B1 =< T (=< E1 if I1 is
%   closed); an interval when B1 =< B0 and, if I1 is closed, I0 is closed and E0 =< E1.

interval_during(I0, I1) :-
    nonvar(I0), time_term(I0, T), number(T), !,
    interval(I1, [B1|R1]),
    B1 =< T,
    ( R1 = [E1] -> T =< E1 ; true ).
interval_during(I0, I1) :-
    interval(I0, [B0|R0]),
    interval(I1, [B1|R1]),
    B1 =< B0,
    ( R1 = [E1] -> R0 = [E0], E0 =< E1 ; true ).

%!  interval_overlaps(?I0, ?I1) is nondet.
%
%   The kinetic temporal.pl relation: the intervals intersect, endpoints included
%   (B0 =< E1 and E0 >= B1); symmetric. An open interval [B] reaches to infinity.

interval_overlaps(I0, I1) :-
    interval(I0, [B0|R0]),
    interval(I1, [B1|R1]),
    (   R0 = [E0], R1 = [E1] -> B0 =< E1, E0 >= B1
    ;   R0 = [E0] -> B1 < E0
    ;   R1 = [E1] -> B0 < E1
    ;   true
    ).

%!  comp_duration(?I, -Duration) is nondet.
%
%   Duration is End - Start of interval/2 (comp_temporal's comp_duration/2).

comp_duration(I, D) :-
    interval(I, [S, E]),
    D is E - S.

% ---- triples ------------------------------------------------------------------------

%!  placekb_rdf(?S, ?P, ?O) is nondet.
%
%   A triple of an ingested OWL file (episode log or ontology), as rdf/3 of semweb
%   gives it: S and P are full IRIs (or '_:' blank nodes), O an IRI atom or
%   literal(type(Datatype, Text)), literal(lang(Lang, Text)) or literal(Text). Bound
%   arguments may be written Prefix:Local. A triple in several files is one answer.
%   Answers are in no particular order.

placekb_rdf(S, P, O) :-
    '$placekb_triple'(_, S, P, O).

%!  placekb_rdf_export(+Episode) is det.
%
%   Loads the triples of Episode's OWL log into semweb's rdf_db (graph: the episode's
%   name), and those of every ingested ontology (graph: its file name) unless that
%   graph is loaded, so that KnowRob's own rdf_has-based code runs on them. Episode is
%   any form an episode argument accepts; existence_error for an unknown one.

placekb_rdf_export(Episode) :-
    must_be(nonvar, Episode),
    (   ep_tag(Episode, Name)
    ->  true
    ;   existence_error(placekb_episode, Episode)
    ),
    use_module(library(semweb/rdf_db), []),
    forall('$placekb_triple'(Name, S, P, O),
           rdf_db:rdf_assert(S, P, O, Name)),
    '$placekb_ontologies'(Ontologies),
    forall(( member(G, Ontologies), \+ rdf_db:rdf_graph(G) ),
           forall('$placekb_triple'(G, S, P, O),
                  rdf_db:rdf_assert(S, P, O, G))).

%!  placement(?Episode, ?Object, ?Type, -Storage, -Destination, ?Arm) is nondet.
%
%   One extracted (or CSV-imported) placement: Storage = storage(Surface, X, Y, Yaw),
%   Destination = destination(Surface, X, Y, Yaw) in the map frame, Arm is 'LEFT' or
%   'RIGHT'. Missing values are 'NIL'. Type may be a VR type or an alias (bowl); unlike
%   obj_type/2, which keeps KnowRob's naming (the logged classes only).

% ---- conjunctions as one SQL join ---------------------------------------------------

%!  placekb_join(+Conjunction, -Goal) is semidet.
%
%   Goal runs Conjunction as one SQL join when it is a conjunction that starts with at
%   least two of: u_occurs/4,5, event_type/2 and obj_type/2 on an event of an earlier
%   u_occurs, acted_on/2 with a bound type on such an event, object_acted_on/2 and
%   u_acted_on/2 on one, comparisons (<, =<, >, >=, =:=, =\=) between times of earlier
%   u_occurs goals or numbers, and ep_inst(E) for the episode variable of a later
%   u_occurs; Goal is '$placekb_join'(Goals) followed by the rest of the conjunction.
%   Clauses written in a file and goals given to `placekb query` get this by goal
%   expansion (user:goal_expansion/2), wherever these predicates are imported from
%   library(placekb); set the flag placekb_join to false to turn it off. The answers are
%   those of the conjunction, in its order, with two exceptions: acted_on/2 counts as one
%   answer per event (not one per distinct matching class of its objects), and an event
%   name shared by two episodes is not matched across them.

placekb_join(Conj, Goal) :-
    conj_goals(Conj, Goals),
    join_prefix(Goals, [], [], Join, Rest),
    exclude(==(skip), Join, Compiled),
    Compiled = [_|_],
    length(Join, N), N >= 2,
    (   Rest == []
    ->  Goal = placekb:'$placekb_join'(Compiled)
    ;   goals_conj(Rest, RestConj),
        Goal = (placekb:'$placekb_join'(Compiled), RestConj)
    ).

conj_goals(Conj, Goals) :-
    nonvar(Conj), Conj = (A, B), !,
    conj_goals(A, GA),
    conj_goals(B, GB),
    append(GA, GB, Goals).
conj_goals(G, [G]).

goals_conj([G], G) :- !.
goals_conj([G|Gs], (G, C)) :- goals_conj(Gs, C).

% join_prefix(+Goals, +Roles0, +Events0, -Join, -Rest): Roles are Var-Role pairs of the
% variables seen, Events the event arguments of the u_occurs goals so far.
join_prefix([G|Gs], Roles0, Events0, [J|Js], Rest) :-
    join_goal(G, Gs, Roles0, Roles, Events0, Events, J), !,
    join_prefix(Gs, Roles, Events, Js, Rest).
join_prefix(Rest, _, _, [], Rest).

join_goal(G, _, _, _, _, _, _) :- var(G), !, fail.
join_goal(ep_inst(E), Later, R, R, Ev, Ev, skip) :-
    var(E), \+ role_of(E, R, _),
    member(U, Later), occurs_goal(U, E0, _, _, _, _), E0 == E, !.
join_goal(G, _, R0, R, Ev0, [V|Ev0], G) :-
    occurs_goal(G, E, V, Ty, S, T), !,
    join_arg(E, episode, R0, R1),
    join_arg(V, event, R1, R2),
    ( Ty == none -> R3 = R2 ; type_arg(Ty, R2, R3) ),
    join_arg(S, time, R3, R4),
    join_arg(T, time, R4, R).
join_goal(G, _, R0, R, Ev, Ev, G) :-
    ( G = event_type(V, Ty) ; G = obj_type(V, Ty) ), !,
    known_event(V, Ev),
    type_arg(Ty, R0, R).
join_goal(acted_on(V, Ty), _, R, R, Ev, Ev, acted_on(V, Ty)) :- !,
    known_event(V, Ev),
    ground(Ty), type_term(Ty).
join_goal(G, _, R0, R, Ev, Ev, G) :-
    ( G = object_acted_on(V, O) ; G = u_acted_on(V, O) ), !,
    known_event(V, Ev),
    join_arg(O, object, R0, R).
join_goal(G, _, R, R, Ev, Ev, G) :-
    compound(G), compound_name_arity(G, Op, 2),
    memberchk(Op, [<, =<, >, >=, =:=, =\=]), !,
    G =.. [_, A, B],
    time_operand(A, R), time_operand(B, R).

occurs_goal(u_occurs(E, V, S, T), E, V, none, S, T).
occurs_goal(u_occurs(E, V, Ty, S, T), E, V, Ty, S, T).

known_event(V, Events) :-
    member(E, Events), E == V, !.

type_arg(Ty, R0, R) :-
    (   var(Ty) -> join_arg(Ty, type, R0, R)
    ;   ground(Ty), type_term(Ty), R = R0
    ).

type_term(A) :- atom(A), !.
type_term(P:L) :- atom(P), atom(L).

% A variable keeps one role; a bound argument must be an atom, a number or Prefix:Local.
join_arg(X, Role, R0, R) :-
    var(X), !,
    (   role_of(X, R0, Role0)
    ->  Role0 == Role, R = R0
    ;   R = [X-Role|R0]
    ).
join_arg(X, _, R, R) :-
    ( atomic(X) -> true ; X = P:L, atom(P), atom(L) ).

role_of(X, [Y-Role|T], Found) :-
    (   X == Y -> Found = Role ; role_of(X, T, Found) ).

time_operand(X, _) :- number(X), !.
time_operand(X, R) :- var(X), role_of(X, R, time).

:- multifile user:goal_expansion/2.
:- dynamic user:goal_expansion/2.

user:goal_expansion(Conj, Goal) :-
    nonvar(Conj), Conj = (_, _),
    current_prolog_flag(placekb_join, true),
    (   prolog_load_context(module, M) -> true ; M = user ),
    M \== placekb,
    catch(predicate_property(M:u_occurs(_, _, _, _), imported_from(placekb)), _, fail),
    placekb_join(Conj, Goal).

:- create_prolog_flag(placekb_join, true, [type(boolean), keep(true)]).

%!  '$placekb_cli_main' is det.
%
%   Driver of `placekb query 'GOAL'`: argv ends in DbFile, Goal and MaxSolutions (0 =
%   all). Prints each solution's bindings as `Var = Value` lines, solutions separated
%   by blank lines, `true` for a solution without bindings, or `false`; halts with 0
%   on success, 1 on failure or error. As the SWI-Prolog top level, it leaves out the
%   variables a solution leaves unbound and writes `X = Y` for two that share one.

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
    cli_open(Db),
    term_string(Goal, GoalText, [variable_names(Bindings)]),
    % The expansion a clause in a file gets: conjunctions of KnowRob predicates as one join.
    expand_goal(user:Goal, Expanded),
    nb_setval(placekb_cli_count, 0),
    forall(limited(Max, Expanded),
           print_solution(Bindings)),
    nb_getval(placekb_cli_count, N),
    (   N =:= 0
    ->  format("false~n"), Status = 1
    ;   Status = 0
    ).

% `placekb query` opens the store read-write, or read-only when this process may not
% write it (a query only reads, mostly); a missing store is an error (SPEC §11).
cli_open(Db) :-
    catch(placekb_open(Db),
          error(permission_error(open, placekb_store, _), _),
          placekb_open(Db, [read_only(true)])).

limited(0, Goal) :- !, call(Goal).
limited(Max, Goal) :- limit(Max, Goal).

print_solution(Bindings) :-
    nb_getval(placekb_cli_count, N0),
    N is N0 + 1,
    nb_setval(placekb_cli_count, N),
    (   N > 1 -> nl ; true ),
    exclude(anonymous, Bindings, Named),
    solution_lines(Named, Lines),
    (   Lines == []
    ->  format("true~n")
    ;   forall(member(Line, Lines), format("~w~n", [Line]))
    ).

% solution_lines(+Named, -Lines): the answer as the SWI-Prolog top level writes it. A
% variable left unbound is omitted (`O = _8184` said nothing); names that share one
% unbound variable are `X = Y` (one line per name after the first); the others
% `Name = Value`, Value written with the names of the query's variables it contains and
% `_A`, `_B`, ... for the fresh ones.
solution_lines(Named, Lines) :-
    partition(unbound_binding, Named, Unbound, Bound),
    alias_lines(Unbound, AliasLines, VarNames0),
    term_variables(Bound, Vs),
    exclude(named_var(VarNames0), Vs, Fresh),
    fresh_names(Fresh, 0, FreshNames),
    append(VarNames0, FreshNames, VarNames),
    findall(Line,
            ( member(Name = Value, Bound),
              format(atom(Line), "~w = ~W",
                     [Name, Value, [quoted(true), numbervars(true), variable_names(VarNames)]]) ),
            BoundLines),
    append(AliasLines, BoundLines, Lines).

% The unbound ones by the variable they share, in query order: `X = Y` for each name
% after the first of a group; VarNames names each variable by the last name of its group.
alias_lines([], [], []).
alias_lines([Name = V|T], Lines, [Last = V|VarNames]) :-
    partition(binding_of(V), T, Same, Rest),
    findall(S, member(S = _, Same), Others),
    aliases_of([Name|Others], Lines0, Last),
    alias_lines(Rest, Lines1, VarNames),
    append(Lines0, Lines1, Lines).

unbound_binding(_ = V) :- var(V).

binding_of(V, _ = W) :- W == V.

named_var(VarNames, V) :- member(_ = W, VarNames), W == V, !.

aliases_of([Name], [], Name).
aliases_of([A, B|T], [Line|Lines], Last) :-
    format(atom(Line), "~w = ~w", [A, B]),
    aliases_of([B|T], Lines, Last).

fresh_names([], _, []).
fresh_names([V|Vs], I, [Name = V|Names]) :-
    fresh_name(I, Name),
    I1 is I + 1,
    fresh_names(Vs, I1, Names).

fresh_name(I, Name) :-
    L is 0'A + I mod 26,
    (   I < 26
    ->  format(atom(Name), "_~c", [L])
    ;   K is I // 26,
        format(atom(Name), "_~c~w", [L, K])
    ).

anonymous(Name = _) :- sub_atom(Name, 0, _, _, '_').


                 /*******************************
                 *           MESSAGES           *
                 *******************************/

:- multifile prolog:message//1.

%   print_message/2 of placekb's errors: one line, naming the predicate called and
%   what went wrong. Errors with a message in their context (every error raised from
%   C++, each naming its file, type or key) print that message; the others get theirs
%   here. ISO errors about argument types and domains keep SWI-Prolog's wording.

prolog:message(error(Formal, context(Context, Msg))) -->
    { placekb_context(Context, Prefix) },
    placekb_message(Formal, Msg, Prefix).
prolog:message(error(placekb_error(Msg), Context)) -->
    { \+ placekb_context_of(Context) },
    [ 'placekb: ~w'-[Msg] ].

placekb_context_of(context(Context, _)) :-
    placekb_context(Context, _).

% The `Name/Arity: ' prefix of an error raised by a placekb predicate.
placekb_context(placekb:Name/Arity, '~q/~w: '-[Name, Arity]) :-
    atom(Name),
    integer(Arity).

placekb_message(placekb_error(Msg), _, Prefix) -->
    !,
    [ Prefix, '~w'-[Msg] ].
placekb_message(Formal, Msg, Prefix) -->
    { placekb_formal(Formal),
      ( string(Msg) ; atom(Msg), Msg \== '' )
    },
    !,
    [ Prefix, '~w'-[Msg] ].
placekb_message(existence_error(placekb_store, current), _, Prefix) -->
    !,
    [ Prefix, 'no placekb store is open (placekb_open/1,2 opens one)' ].
placekb_message(existence_error(placekb_store, Handle), _, Prefix) -->
    !,
    [ Prefix, 'the placekb store ~p is closed'-[Handle] ].
placekb_message(existence_error(episode, Episode), _, Prefix) -->
    !,
    [ Prefix, 'no episode ~q in the current store'-[Episode] ].
placekb_message(existence_error(actor, Actor), _, Prefix) -->
    !,
    [ Prefix, 'no actor ~q in that episode'-[Actor] ].
placekb_message(domain_error(placekb_store_file, File), _, Prefix) -->
    !,
    [ Prefix, '~q cannot be a placekb store: give a file name (each thread opens \c
               its own connection, so an in-memory database would be empty in the others)'-[File] ].
placekb_message(permission_error(Action, placekb_store, Culprit), _, Prefix) -->
    !,
    [ Prefix, 'no permission to ~w the placekb store ~p'-[Action, Culprit] ].

% The formal terms placekb raises with a message.
placekb_formal(existence_error(_, _)).
placekb_formal(domain_error(_, _)).
placekb_formal(type_error(_, _)).
placekb_formal(permission_error(_, _, _)).
