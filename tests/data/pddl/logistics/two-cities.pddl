; Two cities with an airport and a post office each; one package each way.
(define (problem logistics-two-cities)
  (:domain logistics)
  (:objects plane - airplane
            truck1 truck2 - truck
            city1 city2 - city
            apt1 apt2 - airport
            pos1 pos2 - location
            pkg1 pkg2 - package)
  (:init (at plane apt1)
         (at truck1 pos1) (at truck2 apt2)
         (in-city pos1 city1) (in-city apt1 city1)
         (in-city pos2 city2) (in-city apt2 city2)
         (at pkg1 pos1) (at pkg2 pos2))
  (:goal (and (at pkg1 pos2) (at pkg2 apt1))))
