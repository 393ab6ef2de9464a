; Two cities, three packages: two go to the other city, one across town.
(define (problem logistics-three)
  (:domain logistics)
  (:objects plane - airplane
            truck1 truck2 - truck
            city1 city2 - city
            apt1 apt2 - airport
            pos1 pos2 - location
            pkg1 pkg2 pkg3 - package)
  (:init (at plane apt1) (at truck1 pos1) (at truck2 pos2)
         (in-city pos1 city1) (in-city apt1 city1) (in-city pos2 city2) (in-city apt2 city2)
         (at pkg1 pos1) (at pkg2 apt1) (at pkg3 pos2))
  (:goal (and (at pkg1 apt2) (at pkg2 pos2) (at pkg3 apt2))))
